# The sensors service: library (in-process use and tests) + the qvsim-sensors binary.
add_library(qvsim_sensors_service sensors_service.cpp)
target_include_directories(qvsim_sensors_service PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(qvsim_sensors_service PUBLIC qvsim_service_common qvsim_estimation PRIVATE qvsim_warnings)

add_executable(qvsim-sensors main.cpp)
target_link_libraries(qvsim-sensors PRIVATE qvsim_sensors_service qvsim_warnings)
