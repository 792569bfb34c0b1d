vmpc_library(data_collection
  SOURCES src/recorder.cc src/collector.cc src/progress.cc
  PUBLIC_DEPS vmpc::robot vmpc::dataset vmpc::config)

vmpc_test(data_collection
  SOURCES tests/recorder_test.cc tests/collector_test.cc tests/progress_test.cc
  DEPS vmpc::data_collection vmpc::sim)
