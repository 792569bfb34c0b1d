add_subdirectory(core)
add_subdirectory(config)
add_subdirectory(testing)
add_subdirectory(dataset)
