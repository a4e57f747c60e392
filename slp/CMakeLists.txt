# The SLP engine: MAP, DAPA, trust-region SLP, observers, results.
add_library(slp_core
  src/options.cpp
  src/report.cpp
  src/engine.cpp)
add_library(slp::core ALIAS slp_core)
target_include_directories(slp_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(slp_core PUBLIC slp_solvers PRIVATE Eigen3::Eigen)

# slp::slp = engine + LP backends.
add_library(slp INTERFACE)
add_library(slp::slp ALIAS slp)
target_link_libraries(slp INTERFACE slp_core slp_solvers)
