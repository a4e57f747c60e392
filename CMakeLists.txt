cmake_minimum_required(VERSION 3.25)
project(slp VERSION 0.1.0 LANGUAGES CXX)

# Release unless told otherwise: the engine is numerical code.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SLP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SLP_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

add_compile_options(-Wall -Wextra)
# GCC 12's -Wrestrict misfires inside libstdc++'s std::string at -O2
# (GCC bug 105329); it reports nothing about our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
if(SLP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)

add_subdirectory(solvers)
add_subdirectory(slp)
add_subdirectory(problems)
add_subdirectory(apps)

if(SLP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# Install rules and the slp CMake package (find_package(slp CONFIG)).
include(cmake/install.cmake)

if(SLP_FUZZ)
  add_subdirectory(fuzz)
endif()
