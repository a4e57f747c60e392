# Command-line tools.
add_subdirectory(pathplan)
add_subdirectory(slp)
add_subdirectory(validate)
add_subdirectory(bench)
add_subdirectory(slp-study)
