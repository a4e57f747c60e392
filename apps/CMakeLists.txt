# Command-line tools.
add_subdirectory(slp)
