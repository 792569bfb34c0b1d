vmpc_library(viz
  SOURCES src/image.cc
  PUBLIC_DEPS vmpc::core
  PRIVATE_DEPS ${OpenCV_LIBS})
target_include_directories(vmpc_viz PRIVATE ${OpenCV_INCLUDE_DIRS})

vmpc_test(viz
  SOURCES tests/image_test.cc
  DEPS vmpc::viz)
