# libFuzzer targets (issue 7, "Hostile input"): the scenario loaders, every topic validator, and
# the MCAP reader and recovery. They build in the preset `asan` tree (clang, ASan + UBSan,
# build-asan/); `cmake --build --preset fuzz` builds only them. tools/test.sh runs each for a
# bounded time in CI, seeded from fuzz/corpus/<target>/.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "QVSIM_FUZZ needs clang's libFuzzer: configure with `cmake --preset asan`")
endif()

# libFuzzer's coverage hooks (edge counters, comparison tracing) go where the fuzzers look: the
# libraries they link and the fuzz sources. The rest of the tree (bus, estimation, services,
# launch, tools, the tests) carries ASan + UBSan alone: the hooks there guided no fuzzer and cost
# compile time and the sanitizer suite's run time.
foreach(fuzzed qvsim_physics qvsim_messages qvsim_core qvsim_mcap)
  target_compile_options(${fuzzed} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

add_library(qvsim_fuzz_support STATIC field_codec.cpp message_codec.cpp message_contract.cpp scenario_oracle.cpp
                                      mem_file.cpp)
target_include_directories(qvsim_fuzz_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(qvsim_fuzz_support PUBLIC qvsim_messages qvsim_core qvsim_mcap PRIVATE qvsim_warnings)
target_compile_options(qvsim_fuzz_support PUBLIC -fsanitize=fuzzer-no-link)

add_custom_target(qvsim_fuzzers)

# qvsim_add_fuzzer(NAME SOURCE [DEFINITIONS ...]): the libFuzzer executable build-asan/fuzz/NAME.
function(qvsim_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE qvsim_fuzz_support qvsim_warnings)
  target_compile_definitions(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(qvsim_fuzzers ${name})
endfunction()

qvsim_add_fuzzer(sim_scenario_fuzzer sim_scenario_fuzzer.cpp)
qvsim_add_fuzzer(physics_scenario_fuzzer physics_scenario_fuzzer.cpp)
qvsim_add_fuzzer(mcap_reader_fuzzer mcap_reader_fuzzer.cpp)
qvsim_add_fuzzer(mcap_recover_fuzzer mcap_recover_fuzzer.cpp)
qvsim_add_fuzzer(mcap_chunk_fuzzer mcap_chunk_fuzzer.cpp)
foreach(pair truth_state:TruthState vector_measurement:VectorMeasurement gyro_measurement:GyroMeasurement
             attitude_estimate:AttitudeEstimate actuator_command:ActuatorCommand service_status:ServiceStatus
             event:Event fault_command:FaultCommand)
  string(REPLACE ":" ";" pair ${pair})
  list(GET pair 0 topic)
  list(GET pair 1 type)
  qvsim_add_fuzzer(${topic}_validator_fuzzer message_validator_fuzzer.cpp QVSIM_FUZZ_MESSAGE=qvsim::messages::${type})
endforeach()

# Writes the binary seed corpora (see write_seeds.cpp); not a fuzzer, so libFuzzer's main is not linked.
add_executable(qvsim_fuzz_seeds write_seeds.cpp)
target_link_libraries(qvsim_fuzz_seeds PRIVATE qvsim_fuzz_support qvsim_warnings)
set_target_properties(qvsim_fuzz_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
add_dependencies(qvsim_fuzzers qvsim_fuzz_seeds)
