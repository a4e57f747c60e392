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
slp_add_test_dir(path slp::path)
