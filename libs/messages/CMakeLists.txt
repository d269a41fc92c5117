# DDS-free domain types of every topic (idl/qvsim.idl) and one validator per type. Services use
# these; only libs/bus/<backend> converts them to generated wire types.
file(GLOB QVSIM_MESSAGES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qvsim_messages ${QVSIM_MESSAGES_SOURCES})
target_include_directories(qvsim_messages PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(qvsim_messages PUBLIC qvsim_physics Eigen3::Eigen PRIVATE qvsim_warnings)
