# The Luh & Lin (1981) manipulator path problem as an slp::Problem plug-in,
# its path-file reader, geometry, trajectory sampler and plotting.
file(GLOB SLP_PATH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(slp_path ${SLP_PATH_SOURCES})
add_library(slp::path ALIAS slp_path)
target_include_directories(slp_path PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(slp_path PUBLIC slp::slp Eigen3::Eigen nlohmann_json::nlohmann_json)
