# pathplan: the path-planning command line tool. The commands live in a
# small library so that tests and benchmarks run exactly the same code.
add_library(pathplan_core STATIC plan.cpp commands.cpp heap.cpp)
target_include_directories(pathplan_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pathplan_core PUBLIC slp::path nlohmann_json::nlohmann_json)

add_executable(pathplan main.cpp)
target_link_libraries(pathplan PRIVATE pathplan_core CLI11::CLI11)
