vmpc_library(sim
  SOURCES src/gl_context.cc src/mujoco_errors.cc src/scene.cc src/sim_robot.cc
  PUBLIC_DEPS vmpc::robot
  PRIVATE_DEPS vmpc::flow vmpc::viz mujoco::mujoco ${CMAKE_DL_LIBS})

vmpc_test(sim
  SOURCES tests/gl_context_test.cc tests/mujoco_errors_test.cc tests/scene_test.cc tests/sim_robot_test.cc
  DEPS vmpc::sim vmpc::viz vmpc::config mujoco::mujoco)
