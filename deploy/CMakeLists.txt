# The closed loop: where the object is (estimators), what the predictor says
# each plan does (predictor cost, or the simulator as the model), and one
# episode of visual MPC.
vmpc_library(deploy
  SOURCES src/estimators.cc src/predictor_cost.cc src/episode.cc src/episode_recorder.cc src/runner.cc src/benchmark.cc
    src/sim_predictor.cc
  PUBLIC_DEPS vmpc::task vmpc::planning vmpc::predictor vmpc::registration vmpc::robot
  PRIVATE_DEPS vmpc::sim vmpc::flow vmpc::core vmpc::viz mujoco::mujoco ${OpenCV_LIBS})
target_include_directories(vmpc_deploy PRIVATE ${OpenCV_INCLUDE_DIRS})

vmpc_test(deploy
  SOURCES tests/estimators_test.cc tests/predictor_cost_test.cc tests/episode_test.cc tests/episode_recorder_test.cc tests/runner_test.cc tests/benchmark_test.cc tests/test_doubles.cc
    tests/sim_predictor_test.cc
  DEPS vmpc::deploy vmpc::sim vmpc::flow vmpc::testing mujoco::mujoco)
