find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE qvsim_physics benchmark::benchmark qvsim_warnings)
  if(TARGET qvsim_estimation)
    target_link_libraries(${name} PRIVATE qvsim_estimation)
  endif()
endforeach()

# pipeline_bench (docs/performance.md, "Distributed pipeline"): runs `qvsim run` as a child, so it
# needs the CLI and the service binaries built next to it, and the service libraries for its
# in-process runs.
if(TARGET pipeline_bench)
  find_package(yaml-cpp REQUIRED)
  target_sources(pipeline_bench PRIVATE pipeline_latency.cpp pipeline_child.cpp chain_relay.cpp pipeline_startup.cpp)
  target_link_libraries(pipeline_bench PRIVATE qvsim_bus qvsim_process qvsim_service_common qvsim_dynamics_service
                                               qvsim_sensors_service qvsim_estimator_service
                                               qvsim_controller_service yaml-cpp)
  target_compile_definitions(pipeline_bench PRIVATE QVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                    QVSIM_BIN_DIR="$<TARGET_FILE_DIR:qvsim>")
  add_dependencies(pipeline_bench qvsim chain_relay_child)
  # The relay part's processes (chain_relay.hpp): the bus alone, next to pipeline_bench.
  add_executable(chain_relay_child chain_relay_child.cpp)
  target_link_libraries(chain_relay_child PRIVATE qvsim_bus qvsim_warnings)
endif()

# estimation_bench: the filters on the Fig. 9 scenario (libs/experiments).
if(TARGET estimation_bench)
  target_link_libraries(estimation_bench PRIVATE qvsim_experiments)
endif()

# recorder_bench (docs/performance.md, "Recording"): RecorderService against a plain reader.
if(TARGET recorder_bench)
  target_link_libraries(recorder_bench PRIVATE qvsim_bus qvsim_recorder_service)
endif()
