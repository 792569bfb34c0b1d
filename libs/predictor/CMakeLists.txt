vmpc_library(predictor
  SOURCES src/conv_lstm.cc src/video_predictor.cc src/video_discriminator.cc src/learned_predictor.cc
  PUBLIC_DEPS vmpc::flow vmpc::dataset vmpc::config
  PRIVATE_DEPS vmpc::run_folder)

vmpc_test(predictor
  SOURCES tests/conv_lstm_test.cc tests/video_predictor_test.cc tests/video_discriminator_test.cc tests/learned_predictor_test.cc
  DEPS vmpc::predictor)
