# The estimator service: library (in-process use and tests) + the qvsim-estimator binary.
add_library(qvsim_estimator_service estimator_service.cpp command_inputs.cpp)
target_include_directories(qvsim_estimator_service PUBLIC ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(qvsim_estimator_service PUBLIC qvsim_service_common qvsim_estimation PRIVATE qvsim_warnings)

add_executable(qvsim-estimator main.cpp)
target_link_libraries(qvsim-estimator PRIVATE qvsim_estimator_service qvsim_warnings)
