# Example plug-ins: problems built as MODULE libraries and loaded at run time
# with `slp --plugin <file>` (see docs/plugins.md).

# HS071 (Hock & Schittkowski problem 71) with a choice of derivatives:
# hand-written, Eigen AutoDiff, or finite differences.
add_library(slp_example_hs071 MODULE hs071_plugin.cpp)
set_target_properties(slp_example_hs071 PROPERTIES
  OUTPUT_NAME hs071 PREFIX "lib" CXX_VISIBILITY_PRESET hidden)
# slp::core for the derivative helpers; Eigen for AutoDiff. The SLP engine
# itself is not needed inside a plug-in: the program that loads it solves.
target_link_libraries(slp_example_hs071 PRIVATE slp::core Eigen3::Eigen)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang" AND NOT APPLE)
  # Keep the static slp::core copy inside the plug-in private.
  target_link_options(slp_example_hs071 PRIVATE "LINKER:--exclude-libs,ALL")
endif()
