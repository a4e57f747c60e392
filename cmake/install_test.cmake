# install_test.cmake — run by ctest (nl.InstallPackage.OutsideProjectBuilds):
# installs the "slp" component to <build>/install-test/prefix, then
# configures, builds and runs tests/nl/install_consumer against it.
set(_root ${SLP_BINARY_DIR}/install-test)
file(REMOVE_RECURSE ${_root})
set(_prefix ${_root}/prefix)

function(_run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "command failed (${_rc}): ${ARGN}\n${_out}\n${_err}")
  endif()
endfunction()

set(_config_args)
if(SLP_CONFIG)
  set(_config_args --config ${SLP_CONFIG})
endif()
# Everything the component installs must exist (a no-op after a full build).
set(_targets)
foreach(_t ${SLP_INSTALL_TARGETS})
  list(APPEND _targets --target ${_t})
endforeach()
_run(${CMAKE_COMMAND} --build ${SLP_BINARY_DIR} ${_targets} ${_config_args})
_run(${CMAKE_COMMAND} --install ${SLP_BINARY_DIR} --prefix ${_prefix} --component slp
     ${_config_args})
foreach(_f lib/cmake/slp/slpConfig.cmake include/slp/solver.h include/slp/nl/nl_problem.h
        include/slp/derivatives.h include/slp/plugin.h bin/slp)
  if(NOT EXISTS ${_prefix}/${_f})
    message(FATAL_ERROR "not installed: ${_prefix}/${_f}")
  endif()
endforeach()
set(_flags)
if(SLP_SANITIZE)
  # The installed static libraries are instrumented: so must the consumer be.
  set(_flags "-DCMAKE_CXX_FLAGS=-fsanitize=address,undefined"
             "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined")
endif()
_run(${CMAKE_COMMAND} -S ${SLP_SOURCE_DIR}/tests/nl/install_consumer -B ${_root}/build
     -DCMAKE_PREFIX_PATH=${_prefix} -DCMAKE_BUILD_TYPE=Release ${_flags})
_run(${CMAKE_COMMAND} --build ${_root}/build -j2)
if(DEFINED ENV{SLP_NL_DIR})
  set(_nl $ENV{SLP_NL_DIR}/hs022.nl)
else()
  get_filename_component(_nl ${SLP_SOURCE_DIR}/../shared/nl/hs022.nl ABSOLUTE)
endif()
if(NOT EXISTS ${_nl})
  set(_nl /work/shared/nl/hs022.nl)
endif()
_run(${_root}/build/consumer ${_nl})
_run(${_prefix}/bin/slp --version)
message(STATUS "installed package OK: ${_prefix}")
