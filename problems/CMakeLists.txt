add_subdirectory(path)
add_subdirectory(nl)
