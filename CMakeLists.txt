cmake_minimum_required(VERSION 3.25)
project(licd VERSION 0.1.0 DESCRIPTION "LiDAR-inertial-camera odometry daemon" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LICD_WERROR "Treat compiler warnings as errors" OFF)
option(LICD_BUILD_TESTS "Build the GoogleTest suite" ON)
option(LICD_BUILD_BENCHMARKS "Build the Google Benchmark runners" ON)
option(LICD_BUILD_FUZZERS "Build libFuzzer targets (clang only; implies ASan/UBSan)" OFF)

include(cmake/LicdWarnings.cmake)
include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)

if(LICD_BUILD_FUZZERS)
  # Instrument every own library for coverage and sanitizers; the fuzz mains link libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Layers. Dependencies point one way: core <- drivers <- daemon; tools may use anything.
add_subdirectory(core)
add_subdirectory(drivers)
add_subdirectory(daemon)
add_subdirectory(tools)

if(LICD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LICD_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

include(cmake/LicdPackaging.cmake)  # man pages (help2man) and the Debian package (scripts/package.sh)
