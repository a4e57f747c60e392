add_subdirectory(path)
add_subdirectory(nl)
add_subdirectory(examples)
