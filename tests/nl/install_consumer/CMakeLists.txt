# A tiny outside project built against the installed slp package
# (cmake/install_test.cmake runs it).
cmake_minimum_required(VERSION 3.25)
project(slp_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(slp 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE slp::slp slp::nl)
if(TARGET slp::path)
  target_compile_definitions(consumer PRIVATE SLP_HAVE_PATH_TARGET=1)
endif()
