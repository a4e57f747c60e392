# pathplan-validate: randomized validation of the planner (issue #8). The
# generator and the checks are a library so that tests/reliability replays
# saved cases through exactly the same code.
add_library(pathplan_validate_core STATIC random_paths.cpp checks.cpp)
target_include_directories(pathplan_validate_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pathplan_validate_core PUBLIC pathplan_core slp::path)

find_package(Threads REQUIRED)
add_executable(pathplan-validate main.cpp)
target_link_libraries(pathplan-validate PRIVATE pathplan_validate_core CLI11::CLI11 Threads::Threads)
