# c10d (Gloo) data parallelism.  Debian's LibTorch is built with Gloo; its
# c10d headers need the Gloo headers (libgloo-dev) and USE_C10D_GLOO.
find_library(GLOO_LIBRARY gloo REQUIRED)
vmpc_library(distributed
  SOURCES src/process_group.cc
  PUBLIC_DEPS vmpc::core
  PRIVATE_DEPS ${TORCH_LIBRARIES} ${GLOO_LIBRARY})
target_compile_definitions(vmpc_distributed PRIVATE USE_C10D_GLOO)

if(VMPC_BUILD_TESTS)
  add_executable(distributed_worker tests/distributed_worker.cc)
  target_link_libraries(distributed_worker PRIVATE vmpc::distributed ${TORCH_LIBRARIES})
  vmpc_test(distributed
    SOURCES tests/process_group_test.cc
    DEPS vmpc::distributed vmpc::testing vmpc::config)
  target_compile_definitions(distributed_test PRIVATE VMPC_DISTRIBUTED_WORKER="$<TARGET_FILE:distributed_worker>")
  add_dependencies(distributed_test distributed_worker)
endif()
