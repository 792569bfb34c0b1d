vmpc_library(core
  SOURCES src/error.cc src/log.cc src/random.cc src/process.cc src/fs.cc src/hash.cc src/image.cc
  PUBLIC_DEPS spdlog::spdlog)

vmpc_test(core
  SOURCES tests/error_test.cc tests/log_test.cc tests/random_test.cc tests/process_test.cc tests/fs_test.cc tests/hash_test.cc tests/image_test.cc tests/text_test.cc tests/clock_test.cc
  DEPS vmpc::core)
