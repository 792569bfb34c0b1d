vmpc_library(planning
  SOURCES src/cem.cc
  PUBLIC_DEPS vmpc::core Eigen3::Eigen)

vmpc_test(planning
  SOURCES tests/cem_test.cc
  DEPS vmpc::planning vmpc::robot)
