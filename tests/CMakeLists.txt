include(GoogleTest)
# One test executable per folder; every .cpp in the folder is part of it.
function(slp_add_test_dir dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT sources)
    return()
  endif()
  set(name ${dir}_tests)
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE GTest::gtest_main ${ARGN})
  target_compile_definitions(${name} PRIVATE
    SLP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SLP_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 TEST_PREFIX "${dir}.")
endfunction()

slp_add_test_dir(lp slp::solvers)
slp_add_test_dir(engine slp::slp Eigen3::Eigen)
if(TARGET engine_tests)
  # The internal headers; sparse_kkt.h includes SPQR's.
  target_include_directories(engine_tests PRIVATE ${PROJECT_SOURCE_DIR}/slp/src
    ${SLP_SUITESPARSE_INCLUDE_DIR})
endif()
slp_add_test_dir(path slp::path)
slp_add_test_dir(nl slp_nl slp::slp nlohmann_json::nlohmann_json Eigen3::Eigen)
slp_add_test_dir(reliability pathplan_validate_core slp_nl slp::path slp::slp)
if(TARGET reliability_tests)
  # Issue #8: the fuzz entry functions run in the normal suite on the corpus.
  target_sources(reliability_tests PRIVATE ${PROJECT_SOURCE_DIR}/fuzz/fuzz_entries.cpp)
  target_include_directories(reliability_tests PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
  add_dependencies(reliability_tests pathplan pathplan-validate)
  target_compile_definitions(reliability_tests PRIVATE
    SLP_PATHPLAN_EXE="$<TARGET_FILE:pathplan>"
    SLP_VALIDATE_EXE="$<TARGET_FILE:pathplan-validate>"
    SLP_SANITIZED=$<BOOL:${SLP_SANITIZE}>)
  # Randomized validation (docs/reliability.md): the trust region on every
  # path, MAP and DAPA on every 10th; far fewer under the sanitizers.
  # Any failure fails the test: a limit beyond 1e-9 relative, "success"
  # without feasibility, an exception, a non-finite number, ...
  if(SLP_SANITIZE)
    set(_slp_validate_args --count 200 --subset-every 4)
  else()
    set(_slp_validate_args --count 10000 --subset-every 10)
  endif()
  add_test(NAME reliability.validate_random
    COMMAND pathplan-validate ${_slp_validate_args} --seed 20240801 --jobs 1
            --out-dir ${PROJECT_BINARY_DIR}/validate-failures)
  set_tests_properties(reliability.validate_random PROPERTIES TIMEOUT 900)
endif()
slp_add_test_dir(bench pathplan_bench_core)
if(TARGET bench_tests)
  # The driver as a user runs it: files alone when only --paper is given.
  add_test(NAME bench.cli_paper_files_alone
    COMMAND pathplan-bench --paper ${PROJECT_SOURCE_DIR}/problems/path/examples/luh-lin-1981.json
            --solvers trust-region --repeat 1 --no-fork --quiet)
  set_tests_properties(bench.cli_paper_files_alone PROPERTIES
    PASS_REGULAR_EXPRESSION "luh-lin-1981.json +- +trust-region +converged"
    FAIL_REGULAR_EXPRESSION "\n10+ "
    TIMEOUT 120)
endif()
slp_add_test_dir(pathplan pathplan_core)
if(TARGET pathplan_tests)
  add_dependencies(pathplan_tests pathplan)
  target_compile_definitions(pathplan_tests PRIVATE PATHPLAN_EXE="$<TARGET_FILE:pathplan>")
endif()
slp_add_test_dir(study slp_study_core)
