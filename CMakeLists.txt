cmake_minimum_required(VERSION 3.25)
project(tnr VERSION 0.1.0 LANGUAGES CXX)

# tnr: LiDAR teach-and-repeat for a Clearpath Husky with a Velodyne HDL-32E.
# Targets follow the design card (docs/DESIGN.md): dependencies point one way,
#   firmware_iface <- drivers, mapping <- localisation, config, and tools/tests use all.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TNR_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TNR_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(TNR_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
# A few unity files per test executable and for the tnr tool: each file parses gtest, Eigen,
# CLI11 and nlohmann once per batch instead of once per file (docs/ci.md).
option(TNR_UNITY_BUILD "Compile the test executables and the tnr tool as unity files" ON)
option(TNR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
# __FILE__ relative to the checkout (gtest's assertions, the unity files' includes): without it
# every test file's preprocessed text holds the clone's absolute path and a clone in another
# folder misses the compiler cache (docs/ci.md).
add_compile_options(-fmacro-prefix-map=${PROJECT_SOURCE_DIR}/=)
if(TNR_BUILD_FUZZERS)
  # Every library is instrumented for coverage; the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TNR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)
find_package(Threads REQUIRED)
find_package(nanoflann REQUIRED)
find_package(TBB REQUIRED)
find_package(Ceres REQUIRED)  # the envelope GP's hyperparameters (seed 001), L-BFGS
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

# Where the tools look for the shipped YAML files when no --config is given: $TNR_CONFIG_DIR,
# then the installed folder when it holds hdl32e.yaml, then this source tree's config/
# (tools/tnr/config_dir.hpp, docs/deploy.md).
set(TNR_CONFIG_DIR "${CMAKE_CURRENT_SOURCE_DIR}/config")
set(TNR_SYSTEM_CONFIG_DIR "/etc/tnr")

add_subdirectory(firmware_iface)
add_subdirectory(config)
add_subdirectory(drivers)
add_subdirectory(mapping)
add_subdirectory(localisation)
add_subdirectory(tools)

# What `cmake --install` puts where, and the Debian package made of it (`--target package`).
include(cmake/Install.cmake)
include(cmake/Packaging.cmake)

if(TNR_BUILD_TESTS OR TNR_BUILD_BENCHMARKS OR TNR_BUILD_FUZZERS)
  enable_testing()
  add_subdirectory(tests)
endif()
