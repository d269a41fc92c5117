cmake_minimum_required(VERSION 3.25)
project(qvsim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(QVSIM_WERROR "Treat compiler warnings as errors" OFF)
option(QVSIM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(QVSIM_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(QVSIM_FUZZ "Build the libFuzzer targets in fuzz/ (clang; preset asan)" OFF)

# Every executable lands in build/bin so the README's paths hold.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_library(qvsim_warnings INTERFACE)
target_compile_options(qvsim_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                                -Wold-style-cast -Woverloaded-virtual)
if(QVSIM_WERROR)
  target_compile_options(qvsim_warnings INTERFACE -Werror)
  # GCC 12 at -O3 reports false out-of-bounds accesses inside libstdc++'s std::string when it
  # inlines `std::string(LITERAL) + "..."` (GCC bugs 105329, 105651): whether it fires depends on
  # the literal's length, here the checkout's path in QVSIM_SOURCE_DIR, so a clone elsewhere
  # failed to build. These stay warnings, printed, not errors.
  target_compile_options(qvsim_warnings INTERFACE
                         $<$<CXX_COMPILER_ID:GNU>:-Wno-error=array-bounds -Wno-error=restrict
                                                  -Wno-error=stringop-overflow -Wno-error=stringop-overread>)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_subdirectory(libs)
add_subdirectory(services)
add_subdirectory(launch)
add_subdirectory(tools)

if(QVSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(QVSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(QVSIM_FUZZ)
  add_subdirectory(fuzz)
endif()
