# libFuzzer harnesses (issue #8). Built only with -DSLP_FUZZ=ON and clang;
# see docs/reliability.md. For coverage of our own code, configure the whole
# tree with -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link (and usually
# -DSLP_SANITIZE=ON); the harnesses themselves link -fsanitize=fuzzer.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SLP_FUZZ=ON needs clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

add_library(slp_fuzz_entries STATIC fuzz_entries.cpp)
target_include_directories(slp_fuzz_entries PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(slp_fuzz_entries PUBLIC pathplan_core slp::path slp_nl slp::slp)

foreach(target fuzz_path fuzz_nl)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE slp_fuzz_entries)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
