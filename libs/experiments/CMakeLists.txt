# The paper's reproductions (qvsim paper: seed §9A/§9B; qvsim fig9: §9C, with the spec's reference
# table as data) and the trajectory runner behind them and qvsim propagate. Physics, estimation and
# core only: no DDS.
file(GLOB experiments_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qvsim_experiments ${experiments_sources})
target_include_directories(qvsim_experiments PUBLIC ${PROJECT_SOURCE_DIR}/libs)
find_package(Threads REQUIRED)
target_link_libraries(qvsim_experiments PUBLIC qvsim_estimation qvsim_physics qvsim_core
                                        PRIVATE Threads::Threads qvsim_warnings)
