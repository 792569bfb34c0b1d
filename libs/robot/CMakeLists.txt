vmpc_library(robot
  SOURCES src/robot.cc src/workspace.cc src/reflex.cc src/exploration.cc
  PUBLIC_DEPS vmpc::core vmpc::config)

vmpc_test(robot
  SOURCES tests/robot_test.cc tests/workspace_test.cc tests/reflex_test.cc tests/exploration_test.cc
  DEPS vmpc::robot vmpc::config)
