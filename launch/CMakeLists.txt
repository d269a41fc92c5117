# The launcher (qvsim_launch, docs/services.md): between the services and the CLI. It starts the
# services as processes (the binaries next to the running executable) or as threads of this
# process, supervises and restarts them, injects the scenario's faults and measures them, monitors
# the run, records it and writes its summary. Includes: "launch/...", the services and libs/.
find_package(spdlog REQUIRED)
file(GLOB launch_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# scenarios/demo.yaml compiled in: the scenario of a run that names none.
set(qvsim_demo_yaml ${PROJECT_SOURCE_DIR}/scenarios/demo.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${qvsim_demo_yaml})
file(READ ${qvsim_demo_yaml} QVSIM_DEMO_YAML)
configure_file(demo_scenario.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/demo_scenario.cpp @ONLY)
add_library(qvsim_launch ${launch_sources} ${CMAKE_CURRENT_BINARY_DIR}/demo_scenario.cpp)
target_include_directories(qvsim_launch PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(qvsim_launch
                      PUBLIC qvsim_bus qvsim_core qvsim_process qvsim_service_common qvsim_dynamics_service
                             qvsim_sensors_service qvsim_estimator_service qvsim_controller_service
                             qvsim_recorder_service spdlog::spdlog
                      PRIVATE qvsim_warnings)
# A process run starts these binaries: they are built with the launcher.
add_dependencies(qvsim_launch qvsim-dynamics qvsim-sensors qvsim-estimator qvsim-controller qvsim-recorder)
