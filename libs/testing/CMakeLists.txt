# Test helpers shared by every library's test binary (temp dirs, gtest main).
vmpc_library(testing
  SOURCES src/temp_dir.cc src/file_size_limit.cc src/main.cc
  PUBLIC_DEPS vmpc::core GTest::gtest
  PRIVATE_DEPS vmpc::runtime)
