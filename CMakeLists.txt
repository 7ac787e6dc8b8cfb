cmake_minimum_required(VERSION 3.20)
project(featline VERSION 0.1.0 DESCRIPTION "Feature extraction from point clouds" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(FEATLINE_BUILD_TOOLS "Build the featline command" ON)
option(FEATLINE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FEATLINE_BUILD_BENCH "Build the benchmarks (bench/; scripts/build --bench)" OFF)
option(FEATLINE_WERROR "Treat warnings as errors" OFF)
option(FEATLINE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nanoflann REQUIRED)  # cmake/Findnanoflann.cmake: Debian ships no config
find_package(Ceres 2 REQUIRED)
find_package(Qhull REQUIRED CONFIG)  # Debian libqhull-dev: the reentrant C API, Qhull::qhull_r
find_package(PNG REQUIRED)  # featline::render writes PNG

add_library(featline_warnings INTERFACE)
target_compile_options(featline_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<BOOL:${FEATLINE_WERROR}>:-Werror>)

add_subdirectory(libfeature)
add_subdirectory(mesher)
add_subdirectory(render)

if(FEATLINE_BUILD_TOOLS)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  add_subdirectory(tools)
endif()

if(FEATLINE_BUILD_TESTS OR FEATLINE_BUILD_BENCH)
  add_subdirectory(tests/support)
endif()

if(FEATLINE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()

if(FEATLINE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(FEATLINE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
