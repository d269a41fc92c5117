# Scenario loading and validation (architecture.md): the one place that reads YAML; and the JSON
# files every service and the launcher write and read (json_file.hpp).
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
file(GLOB QVSIM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qvsim_core ${QVSIM_CORE_SOURCES})
target_include_directories(qvsim_core PUBLIC ${PROJECT_SOURCE_DIR}/libs)
# qvsim_messages for the sample limits (ValidationLimits) a scenario must not exceed.
target_link_libraries(qvsim_core PUBLIC qvsim_physics qvsim_estimation qvsim_messages yaml-cpp nlohmann_json::nlohmann_json
                      PRIVATE qvsim_warnings)
