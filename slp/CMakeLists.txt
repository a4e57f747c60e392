# The SLP engine: MAP, DAPA, trust-region SLP, observers, results.
add_library(slp_core
  src/options.cpp
  src/report.cpp
  src/engine.cpp
  src/nlp_model.cpp
  src/lp_subproblem.cpp
  src/lp_windows.cpp
  src/feasible_point.cpp
  src/trust_region.cpp
  src/kkt.cpp
  src/restoration.cpp
  src/restricted_problem.cpp
  src/derivatives.cpp
  src/plugin.cpp
  src/polish.cpp
  src/sparse_kkt.cpp
  src/eqp_step.cpp)
add_library(slp::core ALIAS slp_core)
target_include_directories(slp_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(slp_core PUBLIC slp_solvers PRIVATE Eigen3::Eigen)

# SuiteSparse (SPQR + CHOLMOD) for the KKT multiplier estimate and the
# Gauss-Newton feasibility restoration (kkt.cpp, restoration.cpp).
find_path(SLP_SUITESPARSE_INCLUDE_DIR SuiteSparseQR.hpp
  PATHS /usr/include/suitesparse PATH_SUFFIXES suitesparse REQUIRED)
find_library(SLP_SPQR_LIBRARY spqr REQUIRED)
find_library(SLP_CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SLP_SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
target_include_directories(slp_core PRIVATE ${SLP_SUITESPARSE_INCLUDE_DIR})
target_link_libraries(slp_core PRIVATE ${SLP_SPQR_LIBRARY} ${SLP_CHOLMOD_LIBRARY}
  ${SLP_SUITESPARSECONFIG_LIBRARY})

# slp::slp = engine + LP backends.
add_library(slp INTERFACE)
add_library(slp::slp ALIAS slp)
target_link_libraries(slp INTERFACE slp_core slp_solvers)
