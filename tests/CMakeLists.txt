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
set(qvsim_repeat_filter "All16/VendorAssignment.*:SecureStartUp.*:LockstepCampaignRepeats.*:CubeSatRunRepeats.*")

# The longest tests start first: ctest -j starts the tests of highest COST first, and a clean tree
# has no timings of its own, so without this the bounded soak (45 s under ASan) may start last and
# run alone at the end of a stage. The COST of every test of an executable: its longest test's
# seconds under ASan in a clean-clone CI run (docs/performance.md, "CI stages"), rounded.
set(qvsim_test_costs system_soak_test=45 tools_qvsim_paper_test=35 system_faults_test=28 system_security_test=22
    system_lockstep_campaign_test=18 physics_variational_integrator_test=16 system_recording_test=15
    system_discovery_test=15 system_qvsim_run_test=15 estimation_gyro_mekf_test=13
    experiments_fig9_experiment_test=12 system_hosts_test=10
    # Not yet measured under ASan (estimates from the default build: 12 s, 5 s, up to 33 s loaded):
    system_cubesat_run_test=15 services_full_loop_test=20 deploy_foxglove_layout_test=10)

# qvsim_add_tests(LIBS lib...): every *_test.cpp in the calling folder becomes one GoogleTest
# executable linked against LIBS, registered with ctest test by test. Tests carry the top folder's
# name (tests/<area>/...) as a label and a target prefix, so a folder split into per-component
# subfolders (tests/services/dynamics/) keeps its test names; suites named Slow* get "slow" instead.
function(qvsim_add_tests)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
  string(REGEX REPLACE "/.*" "" area ${rel})
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  foreach(src ${test_sources})
    get_filename_component(name ${src} NAME_WE)
    set(target ${area}_${name})
    set(cost 0)
    foreach(entry ${qvsim_test_costs})
      if(entry MATCHES "^${target}=([0-9]+)$")
        set(cost ${CMAKE_MATCH_1})
      endif()
    endforeach()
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
                         PROPERTIES LABELS "${area}" TIMEOUT 300 COST ${cost} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
    gtest_discover_tests(${target} TEST_FILTER "${qvsim_repeat_filter}" TEST_LIST ${target}_repeats
                         DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS repeats TIMEOUT 300 COST ${cost} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
    gtest_discover_tests(${target} TEST_FILTER "Slow*" TEST_LIST ${target}_slow DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS slow TIMEOUT 3600 WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  endforeach()
endfunction()

foreach(area physics estimation core messages bus mcap process cli report experiments services launch tools deploy system)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
