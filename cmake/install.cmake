# install.cmake — `cmake --install` rules and the slp CMake package.
#
# Installs the headers, the static libraries, the `slp` executable and the
# example plug-in, plus lib/cmake/slp/{slpConfig,slpConfigVersion,
# slpTargets}.cmake, so that an outside project can do
#
#     find_package(slp CONFIG REQUIRED)
#     target_link_libraries(app PRIVATE slp::slp)     # engine + LP backends
#     target_link_libraries(app PRIVATE slp::nl)      # AMPL .nl models
#     target_link_libraries(app PRIVATE slp::path)    # the path problem
#
# Everything is in the install component "slp" (cmake --install build
# --component slp). Included at the end of the top-level CMakeLists.txt.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(SLP_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/slp)

# Exported names: slp::core, slp::solvers, slp::slp, slp::nl, slp::path.
set(_slp_export_targets)
foreach(_pair slp_core:core slp_solvers:solvers slp:slp slp_nl:nl slp_path:path)
  string(REPLACE ":" ";" _pair "${_pair}")
  list(GET _pair 0 _target)
  list(GET _pair 1 _name)
  if(TARGET ${_target})
    set_target_properties(${_target} PROPERTIES EXPORT_NAME ${_name})
    list(APPEND _slp_export_targets ${_target})
  endif()
endforeach()

install(TARGETS ${_slp_export_targets}
  EXPORT slpTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT slp
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT slp
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT slp
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Headers: every public include tree.
foreach(_dir slp/include solvers/include problems/nl/include problems/path/include)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${_dir}/slp)
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/${_dir}/slp
      DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT slp
      FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
  endif()
endforeach()

if(TARGET slp_app)
  install(TARGETS slp_app RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT slp)
endif()
if(TARGET slp_example_hs071)
  install(TARGETS slp_example_hs071
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/slp/plugins COMPONENT slp)
endif()

install(EXPORT slpTargets
  NAMESPACE slp::
  DESTINATION ${SLP_INSTALL_CMAKEDIR}
  COMPONENT slp)

configure_package_config_file(
  ${CMAKE_CURRENT_LIST_DIR}/slpConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/slpConfig.cmake
  INSTALL_DESTINATION ${SLP_INSTALL_CMAKEDIR})
write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/cmake/slpConfigVersion.cmake
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMinorVersion)
install(FILES
  ${PROJECT_BINARY_DIR}/cmake/slpConfig.cmake
  ${PROJECT_BINARY_DIR}/cmake/slpConfigVersion.cmake
  DESTINATION ${SLP_INSTALL_CMAKEDIR}
  COMPONENT slp)

# The package test: install the "slp" component into the build tree and
# build a tiny outside project against it (tests/nl/install_consumer).
if(SLP_BUILD_TESTS AND TARGET slp_nl)
  add_test(NAME nl.InstallPackage.OutsideProjectBuilds
    COMMAND ${CMAKE_COMMAND}
      -DSLP_BINARY_DIR=${PROJECT_BINARY_DIR}
      -DSLP_SOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DSLP_CONFIG=$<CONFIG>
      -DSLP_SANITIZE=${SLP_SANITIZE}
      "-DSLP_INSTALL_TARGETS=${_slp_export_targets};slp_app;slp_example_hs071"
      -P ${CMAKE_CURRENT_LIST_DIR}/install_test.cmake)
  set_tests_properties(nl.InstallPackage.OutsideProjectBuilds PROPERTIES
    TIMEOUT 300 LABELS "nl;install")
endif()
