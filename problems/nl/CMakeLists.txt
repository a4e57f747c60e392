# AMPL .nl models as slp::Problem, read through the AMPL Solver Library (ASL).
find_path(SLP_ASL_INCLUDE_DIR asl.h PATH_SUFFIXES ampl-netlib-solvers asl REQUIRED)
find_library(SLP_ASL_LIBRARY NAMES amplsolver REQUIRED)
if(NOT TARGET slp_asl)
  add_library(slp_asl UNKNOWN IMPORTED GLOBAL)
  set_target_properties(slp_asl PROPERTIES
    IMPORTED_LOCATION "${SLP_ASL_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${SLP_ASL_INCLUDE_DIR}")
endif()

add_library(slp_nl src/nl_problem.cpp)
add_library(slp::nl ALIAS slp_nl)
target_include_directories(slp_nl PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(slp_nl PUBLIC slp::slp PRIVATE slp_asl)
