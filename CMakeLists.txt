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

# One precompiled header for the C++ sources of libs/, services/, launch/, tools/ and bench/ (the
# tests have their own, tests/CMakeLists.txt): Eigen, nlohmann-json and the standard headers most sources include
# are parsed once instead of in each of ~130 sources (docs/performance.md, "CI stages"). No macro
# that a target defines differently reaches these headers, so one header serves every target; a
# target that could not use it fails to build (-Winvalid-pch, warnings as errors; clang refuses a
# mismatch outright). The libraries the fuzzers instrument (fuzz/CMakeLists.txt) take a second one
# compiled with the same coverage flag, which clang requires.
function(qvsim_add_pch name)
  file(WRITE ${CMAKE_BINARY_DIR}/${name}.cpp "// the translation unit of ${name}\n")
  add_library(${name} OBJECT ${CMAKE_BINARY_DIR}/${name}.cpp)
  target_link_libraries(${name} PRIVATE Eigen3::Eigen qvsim_warnings)
  target_compile_options(${name} PRIVATE ${ARGN})
  target_precompile_headers(${name} PRIVATE <Eigen/Dense> <nlohmann/json.hpp> <algorithm> <array> <chrono>
                            <cmath> <cstdint> <filesystem> <fstream> <functional> <map> <memory> <mutex> <optional>
                            <sstream> <string> <string_view> <thread> <vector>)
endfunction()
function(qvsim_reuse_pch dir)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target ${targets})
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "STATIC_LIBRARY" OR type STREQUAL "EXECUTABLE")
      get_target_property(options ${target} COMPILE_OPTIONS)
      if(options AND "-fsanitize=fuzzer-no-link" IN_LIST options)
        target_precompile_headers(${target} REUSE_FROM qvsim_pch_fuzzed)
      else()
        target_precompile_headers(${target} REUSE_FROM qvsim_pch)
      endif()
    endif()
  endforeach()
  get_property(subdirectories DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  list(REMOVE_ITEM subdirectories ${PROJECT_SOURCE_DIR}/idl)  # generated code, and idlc's is C
  foreach(subdirectory ${subdirectories})
    qvsim_reuse_pch(${subdirectory})
  endforeach()
endfunction()
qvsim_add_pch(qvsim_pch)
if(QVSIM_FUZZ)
  qvsim_add_pch(qvsim_pch_fuzzed -fsanitize=fuzzer-no-link)
endif()
foreach(dir libs services launch tools)
  qvsim_reuse_pch(${CMAKE_CURRENT_SOURCE_DIR}/${dir})
endforeach()
if(QVSIM_BUILD_BENCH)
  qvsim_reuse_pch(${CMAKE_CURRENT_SOURCE_DIR}/bench)
endif()
