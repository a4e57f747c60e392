# pathplan-bench: long random paths, our SLP algorithms vs Ipopt on the same
# NLP. The driver lives in a small library so the tests call the same code.
add_library(pathplan_bench_core STATIC bench.cpp path_hessian.cpp)
target_include_directories(pathplan_bench_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pathplan_bench_core PUBLIC pathplan_core slp::path)

# Ipopt (pkg-config ipopt) is optional: without it the Ipopt rows are skipped.
pkg_check_modules(IPOPT IMPORTED_TARGET ipopt)
if(IPOPT_FOUND)
  target_sources(pathplan_bench_core PRIVATE ipopt_path.cpp)
  target_compile_definitions(pathplan_bench_core PUBLIC SLP_BENCH_HAVE_IPOPT=1)
  target_link_libraries(pathplan_bench_core PRIVATE PkgConfig::IPOPT)
  message(STATUS "pathplan-bench: Ipopt ${IPOPT_VERSION} found, Ipopt comparison built")
else()
  message(STATUS "pathplan-bench: Ipopt not found, comparison rows skipped")
endif()

add_executable(pathplan-bench main.cpp)
target_link_libraries(pathplan-bench PRIVATE pathplan_bench_core CLI11::CLI11)
