include(GoogleTest)
function(slp_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "SLP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()
