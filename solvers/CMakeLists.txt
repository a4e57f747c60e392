# LP backends behind slp/lp_backend.h.
add_library(slp_solvers
  clp/clp_backend.cpp
  lp_status.cpp)
add_library(slp::solvers ALIAS slp_solvers)
target_include_directories(slp_solvers PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(slp_solvers PRIVATE PkgConfig::CLP)
