vmpc_library(task
  SOURCES src/task.cc
  PUBLIC_DEPS vmpc::robot vmpc::viz
  PRIVATE_DEPS vmpc::config vmpc::core)

vmpc_test(task
  SOURCES tests/task_test.cc
  DEPS vmpc::task vmpc::sim vmpc::testing)
