vmpc_library(registration
  SOURCES src/registration_net.cc src/loss.cc src/learned_registration.cc
  PUBLIC_DEPS vmpc::flow vmpc::config
  PRIVATE_DEPS vmpc::run_folder)

vmpc_test(registration
  SOURCES tests/registration_net_test.cc tests/loss_test.cc tests/learned_registration_test.cc
  DEPS vmpc::registration)
