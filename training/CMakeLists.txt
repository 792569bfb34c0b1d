vmpc_library(training
  SOURCES src/train_loop.cc src/train_data.cc src/image_metrics.cc src/tracking_metrics.cc src/predictor_trainer.cc src/registration_trainer.cc
  PUBLIC_DEPS vmpc::predictor vmpc::registration vmpc::dataset vmpc::viz
  PRIVATE_DEPS vmpc::distributed)

vmpc_test(training
  SOURCES tests/train_loop_test.cc tests/train_data_test.cc tests/image_metrics_test.cc tests/tracking_metrics_test.cc tests/predictor_trainer_test.cc tests/registration_trainer_test.cc
  DEPS vmpc::training)
