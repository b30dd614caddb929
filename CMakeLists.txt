cmake_minimum_required(VERSION 3.25)
# C is needed later: Cyclone's idlc emits C sources.
project(beliefguard VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BELIEFGUARD_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(BELIEFGUARD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BELIEFGUARD_BUILD_TESTS "Build the GoogleTest suites" ON)
option(BELIEFGUARD_BUILD_BENCH "Build the Google Benchmark programs" ON)
# The libFuzzer targets (fuzz/): clang only, every target instrumented for coverage, ASan and
# UBSan. A fuzz tree builds the readers' libraries and the fuzzers and nothing else (no DDS).
option(BELIEFGUARD_FUZZ "Build the libFuzzer targets only (clang; see fuzz/README.md)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

# One place for the project's warning and sanitizer flags; every target links it.
add_library(beliefguard_flags INTERFACE)
target_compile_options(beliefguard_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wnon-virtual-dtor
  $<$<BOOL:${BELIEFGUARD_WERROR}>:-Werror>)
if(BELIEFGUARD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BELIEFGUARD_FUZZ needs clang++ (libFuzzer); use the 'fuzz' preset")
  endif()
  target_compile_options(beliefguard_flags INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
  target_link_options(beliefguard_flags INTERFACE -fsanitize=address,undefined)
elseif(BELIEFGUARD_SANITIZE)
  target_compile_options(beliefguard_flags INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(beliefguard_flags INTERFACE -fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)

# JSON: the CLI's check-log reads decision logs; the tests read the CLI's output.
find_package(nlohmann_json 3 REQUIRED)
add_subdirectory(common)
if(BELIEFGUARD_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()
find_package(CLI11 REQUIRED)
add_subdirectory(services)

if(BELIEFGUARD_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(BELIEFGUARD_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
