# DDS-free math core: Eigen only (architecture rule: no DDS, spdlog or YAML here).
file(GLOB QVSIM_PHYSICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qvsim_physics ${QVSIM_PHYSICS_SOURCES})
target_include_directories(qvsim_physics PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(qvsim_physics PUBLIC Eigen3::Eigen PRIVATE qvsim_warnings)
