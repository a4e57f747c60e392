add_subdirectory(path)
