vmpc_library(flow
  SOURCES src/patch.cc src/warp.cc
  PUBLIC_DEPS vmpc::core ${TORCH_LIBRARIES})
target_include_directories(vmpc_flow PUBLIC ${TORCH_INCLUDE_DIRS})

vmpc_test(flow
  SOURCES tests/patch_test.cc tests/warp_test.cc
  DEPS vmpc::flow)
