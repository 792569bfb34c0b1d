vmpc_library(flow
  SOURCES src/warp.cc
  PUBLIC_DEPS vmpc::core ${TORCH_LIBRARIES})
target_include_directories(vmpc_flow PUBLIC ${TORCH_INCLUDE_DIRS})

vmpc_test(flow
  SOURCES tests/warp_test.cc
  DEPS vmpc::flow)
