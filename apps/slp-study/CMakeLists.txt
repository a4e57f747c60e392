# slp-study: convergence studies (sweeps, tables, performance profiles,
# plots). The logic is a library so that tests/study links exactly the code
# the command line runs.
find_package(Threads REQUIRED)
add_library(slp_study_core STATIC study.cpp runner.cpp summary.cpp plots.cpp paper.cpp commands.cpp)
target_include_directories(slp_study_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(slp_study_core PUBLIC pathplan_core slp::path slp::nl slp::slp
  nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})
target_compile_definitions(slp_study_core PRIVATE
  SLP_STUDY_PAPER_FILE="${PROJECT_SOURCE_DIR}/problems/path/examples/luh-lin-1981.json")

add_executable(slp-study main.cpp)
target_link_libraries(slp-study PRIVATE slp_study_core CLI11::CLI11)
