# Process set-up of vmpc's programs: core's (log level, allocator) and
# LibTorch's intra-op threads; linked by the CLI, the benches and the tests'
# main, so that libs/core itself needs neither LibTorch nor MuJoCo.
vmpc_library(runtime
  SOURCES src/runtime.cc
  PUBLIC_DEPS vmpc::core
  PRIVATE_DEPS ${TORCH_LIBRARIES})

vmpc_test(runtime
  SOURCES tests/runtime_test.cc
  DEPS vmpc::runtime ${TORCH_LIBRARIES})
