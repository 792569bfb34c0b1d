# End-to-end tests of the `vmpc` binary (flags, configs, exit codes, files).
# One intra-op thread each (VMPC_THREADS): ctest runs one test per core.
add_test(NAME cli.synth_inspect_config COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:vmpc>
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME cli.collect COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/collect_test.sh $<TARGET_FILE:vmpc>
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME cli.train COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/train_test.sh $<TARGET_FILE:vmpc>
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME cli.deploy COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/deploy_test.sh $<TARGET_FILE:vmpc>
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
# bad flags, config values, paths and task files from a fixed seed (docs/reliability.md)
add_test(NAME cli.fuzz COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/fuzz_test.py $<TARGET_FILE:vmpc>
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
if(VMPC_WITH_ROS)
  add_test(NAME cli.sawyer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sawyer_test.sh $<TARGET_FILE:vmpc> $<TARGET_FILE:fake_sawyer>
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
endif()
get_property(cli_tests DIRECTORY PROPERTY TESTS)
# the longest tests of the suite: started first (a high COST), so that the unit tests fill the other core
set_tests_properties(${cli_tests} PROPERTIES ENVIRONMENT "VMPC_THREADS=1" COST 1000)
