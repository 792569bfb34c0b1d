# A trained network's run folder (model.pt + <kind>.toml), the same steps for
# the predictor and the registration network.
vmpc_library(run_folder
  SOURCES src/run_folder.cc
  PUBLIC_DEPS vmpc::core
  PRIVATE_DEPS ${TORCH_LIBRARIES})

vmpc_test(run_folder
  SOURCES tests/run_folder_test.cc
  DEPS vmpc::run_folder vmpc::testing ${TORCH_LIBRARIES})
