# The typed publish/subscribe layer (docs/dds.md): the vendor-free API and the in-process backend
# in qvsim_bus, one object library per DDS backend. Only the backend folders see generated or
# vendor headers; each gets only its own vendor's generated include directory (both vendors
# generate a "qvsim.h").
add_subdirectory(${PROJECT_SOURCE_DIR}/idl ${PROJECT_BINARY_DIR}/idl)

# The shipped per-topic QoS table, compiled in (BusConfig.qos_file overrides it).
set(qvsim_qos_yaml ${PROJECT_SOURCE_DIR}/deploy/qos/qvsim_qos.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${qvsim_qos_yaml})
file(READ ${qvsim_qos_yaml} QVSIM_QOS_YAML)
configure_file(qos_default_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/qos_default_text.cpp @ONLY)

# The IDL as the recorder's omgidl schema text, compiled in (bus/idl_schema.hpp).
set(qvsim_idl_file ${PROJECT_SOURCE_DIR}/idl/qvsim.idl)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${qvsim_idl_file})
file(READ ${qvsim_idl_file} QVSIM_IDL_TEXT)
configure_file(idl_schema_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/idl_schema_text.cpp @ONLY)

file(GLOB fastdds_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fastdds/*.cpp)
add_library(qvsim_bus_fastdds OBJECT ${fastdds_sources})
target_link_libraries(qvsim_bus_fastdds PRIVATE qvsim_messages qvsim_idl_fastdds qvsim_warnings)

file(GLOB cyclone_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cyclone/*.cpp)
add_library(qvsim_bus_cyclone OBJECT ${cyclone_sources})
target_link_libraries(qvsim_bus_cyclone PRIVATE qvsim_messages qvsim_idl_cyclone qvsim_warnings)

file(GLOB bus_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/inproc/*.cpp)
add_library(qvsim_bus ${bus_sources} ${CMAKE_CURRENT_BINARY_DIR}/qos_default_text.cpp
                      ${CMAKE_CURRENT_BINARY_DIR}/idl_schema_text.cpp)
target_compile_definitions(qvsim_bus PRIVATE QVSIM_VERSION="${PROJECT_VERSION}")
target_include_directories(qvsim_bus PUBLIC ${PROJECT_SOURCE_DIR}/libs)
find_package(Threads REQUIRED)
target_link_libraries(qvsim_bus PUBLIC qvsim_messages qvsim_core Threads::Threads
                      PRIVATE qvsim_process qvsim_bus_fastdds qvsim_bus_cyclone qvsim_idl_fastdds qvsim_idl_cyclone
                              qvsim_warnings)
