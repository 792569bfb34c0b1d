vmpc_library(dataset
  SOURCES src/schema.cc src/io.cc src/index.cc src/loader.cc src/synth.cc
  PUBLIC_DEPS vmpc::core vmpc::robot ${TORCH_LIBRARIES}
  PRIVATE_DEPS HDF5::HDF5 ZLIB::ZLIB)
target_include_directories(vmpc_dataset PUBLIC ${TORCH_INCLUDE_DIRS})

vmpc_test(dataset
  SOURCES tests/schema_test.cc tests/io_test.cc tests/io_fuzz_test.cc tests/index_test.cc tests/loader_test.cc tests/synth_test.cc
  DEPS vmpc::dataset vmpc::config HDF5::HDF5)
