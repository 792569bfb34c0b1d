# Benchmarks print a table; they are run by hand (never timed in unit tests).
add_executable(bench_loader loader_bench.cc)
target_link_libraries(bench_loader PRIVATE vmpc::dataset vmpc::core)
add_executable(bench_collect collect_bench.cc)
target_link_libraries(bench_collect PRIVATE vmpc::data_collection vmpc::sim vmpc::core)
add_executable(bench_predictor predictor_bench.cc)
target_link_libraries(bench_predictor PRIVATE vmpc::predictor vmpc::core)
add_executable(bench_registration registration_bench.cc)
target_link_libraries(bench_registration PRIVATE vmpc::registration vmpc::core)
