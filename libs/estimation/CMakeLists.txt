# Sensor models, TRIAD, the MEKF family and asynchronous input: Eigen only (no DDS, spdlog, YAML).
file(GLOB QVSIM_ESTIMATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qvsim_estimation ${QVSIM_ESTIMATION_SOURCES})
target_include_directories(qvsim_estimation PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(qvsim_estimation PUBLIC qvsim_physics Eigen3::Eigen PRIVATE qvsim_warnings)
