find_package(GTest REQUIRED)
include(GoogleTest)

# One precompiled header for every test executable: GoogleTest, Eigen and the standard headers
# most tests use are parsed once instead of in each of ~90 test sources (each executable is one
# source, so a per-target header would save nothing). The compilers use it only where the flags
# and macros that reach these headers match, and otherwise silently compile without it.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cpp "// the translation unit of qvsim_test_pch\n")
add_library(qvsim_test_pch OBJECT ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cpp)
target_link_libraries(qvsim_test_pch PRIVATE GTest::gtest Eigen3::Eigen qvsim_warnings)
target_precompile_headers(qvsim_test_pch PRIVATE <gtest/gtest.h> <Eigen/Dense> <chrono> <cmath> <filesystem>
                          <fstream> <map> <sstream> <string> <thread> <vector>)

# Repetition matrices: one run many times over (the 16 vendor assignments, secure starts in a
# row, the lockstep fault campaign on every vendor). They get the label "repeats": the default
# stage runs them; the sanitizer stage, which runs each code path once already (QvsimRun.*,
# SecureRun.*, LockstepCampaign.*), leaves them out for CI's time budget (tools/test.sh).
set(qvsim_repeat_filter "All16/VendorAssignment.*:SecureStartUp.*:LockstepCampaignRepeats.*")

# qvsim_add_tests(LIBS lib...): every *_test.cpp in the calling folder becomes one GoogleTest
# executable linked against LIBS, registered with ctest test by test. Tests carry the folder name
# as a label; suites named Slow* get the label "slow" instead.
function(qvsim_add_tests)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  get_filename_component(area ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  foreach(src ${test_sources})
    get_filename_component(name ${src} NAME_WE)
    set(target ${area}_${name})
    add_executable(${target} ${src})
    set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main qvsim_warnings)
    target_precompile_headers(${target} REUSE_FROM qvsim_test_pch)
    # Suites named Slow* (long soaks, full Monte Carlo campaigns) get the label "slow"; the README's
    # test command runs everything else, and each slow test has a bounded sibling that CI runs.
    # (One label only: gtest_discover_tests flattens a list value into separate properties.)
    # Suites named *Child are helpers that a parent test re-executes in a child process (and checks
    # how many of them ran and passed): not tests of their own, so ctest does not list them.
    # Every test has a bound: a hang fails that test instead of stalling the stage. The longest
    # default-suite test (the bounded soak) takes about 45 s under ASan; SlowSoak about 10 min.
    gtest_discover_tests(${target} TEST_FILTER "-Slow*:*Child.*:${qvsim_repeat_filter}" TEST_LIST ${target}_fast
                         DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS "${area}" TIMEOUT 300 WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
    gtest_discover_tests(${target} TEST_FILTER "${qvsim_repeat_filter}" TEST_LIST ${target}_repeats
                         DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS repeats TIMEOUT 300 WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
    gtest_discover_tests(${target} TEST_FILTER "Slow*" TEST_LIST ${target}_slow DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS slow TIMEOUT 3600 WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  endforeach()
endfunction()

foreach(area physics estimation core messages bus mcap process report experiments services launch tools system)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
