# The one CLI.  Each subcommand lives in its own cmd_<name>.cc and is listed
# explicitly in main.cc (no registration by static initialisation).
add_executable(vmpc
  main.cc cli.cc sim_config.cc cmd_synth.cc cmd_inspect.cc cmd_collect.cc train_config.cc cmd_train_predictor.cc cmd_train_registration.cc deploy_config.cc robot_config.cc points.cc cmd_make_task.cc cmd_deploy.cc cmd_benchmark.cc cmd_preview.cc)
vmpc_unity_sources(vmpc)
target_link_libraries(vmpc PRIVATE vmpc::core vmpc::runtime vmpc::config vmpc::dataset vmpc::viz vmpc::sim vmpc::data_collection vmpc::training vmpc::deploy vmpc::task vmpc::distributed CLI11::CLI11 ${OpenCV_LIBS})
target_include_directories(vmpc PRIVATE ${OpenCV_INCLUDE_DIRS})
if(VMPC_WITH_ROS)
  target_link_libraries(vmpc PRIVATE vmpc::sawyer)
  target_compile_definitions(vmpc PRIVATE VMPC_WITH_ROS=1)
endif()
target_compile_definitions(vmpc PRIVATE VMPC_VERSION="${PROJECT_VERSION}" VMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# `cmake --install build --prefix /opt/vmpc`: the binary and what it runs
# (the benchmark's plot script, found by the binary in ../share/vmpc).
install(TARGETS vmpc RUNTIME DESTINATION bin)
install(FILES ${PROJECT_SOURCE_DIR}/tools/plot_benchmark.py DESTINATION share/vmpc)
