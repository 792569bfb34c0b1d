add_subdirectory(vmpc)
