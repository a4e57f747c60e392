# Command-line tools.
add_subdirectory(pathplan)
add_subdirectory(slp)
