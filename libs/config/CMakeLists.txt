vmpc_library(config
  SOURCES src/config_reader.cc
  PUBLIC_DEPS vmpc::core
  PRIVATE_DEPS tomlplusplus::tomlplusplus)

vmpc_test(config
  SOURCES tests/config_reader_test.cc tests/fields_test.cc
  DEPS vmpc::config)
