# The `slp` command-line solver: AMPL .nl models (also as an AMPL/Pyomo/JuMP
# solver with -AMPL) and plug-in problems. The target is slp_app because
# `slp` is the engine's interface library; the executable is still "slp".
add_executable(slp_app main.cpp run_options.cpp)
set_target_properties(slp_app PROPERTIES OUTPUT_NAME slp)
target_compile_definitions(slp_app PRIVATE SLP_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(slp_app PRIVATE slp::slp slp::nl CLI11::CLI11
  nlohmann_json::nlohmann_json)

# The nl tests run this executable and the example plug-in: make them build
# first and tell the tests where they are. Deferred to the end of the
# top-level directory, where the test targets exist.
function(slp_nl_tests_use_app)
  if(TARGET nl_tests)
    add_dependencies(nl_tests slp_app)
    target_compile_definitions(nl_tests PRIVATE SLP_APP_PATH="$<TARGET_FILE:slp_app>")
    if(TARGET slp_example_hs071)
      add_dependencies(nl_tests slp_example_hs071)
      target_compile_definitions(nl_tests PRIVATE
        SLP_EXAMPLE_PLUGIN="$<TARGET_FILE:slp_example_hs071>")
    endif()
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL slp_nl_tests_use_app)
