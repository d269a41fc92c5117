# These tests run the real build/bin/qvsim binary: they get its path at compile time and are built
# after it.
qvsim_add_tests(LIBS qvsim_core qvsim_physics)
file(GLOB tool_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${tool_tests})
  get_filename_component(name ${src} NAME_WE)
  target_compile_definitions(tools_${name} PRIVATE QVSIM_BINARY="$<TARGET_FILE:qvsim>"
                                                   QVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(tools_${name} qvsim)
endforeach()
# The report tests write synthetic recordings (McapWriter, bus::encode_cdr) and test the report's
# extraction, which lives in the qvsim binary's sources: compiled once here for all of them.
file(GLOB report_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report_*_test.cpp)
file(GLOB report_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/qvsim/report_*.cpp)
list(FILTER report_sources EXCLUDE REGEX "report_command\\.cpp$")
add_library(qvsim_report_for_tests STATIC ${report_sources})
target_include_directories(qvsim_report_for_tests PUBLIC ${PROJECT_SOURCE_DIR}/tools/qvsim)
target_link_libraries(qvsim_report_for_tests PUBLIC qvsim_bus qvsim_mcap qvsim_service_common PRIVATE qvsim_warnings)
foreach(src ${report_tests})
  get_filename_component(name ${src} NAME_WE)
  target_link_libraries(tools_${name} PRIVATE qvsim_report_for_tests)
endforeach()
# The launcher's process sampling, compiled from its source for its unit test.
target_sources(tools_resource_usage_test PRIVATE ${PROJECT_SOURCE_DIR}/tools/qvsim/resource_usage.cpp)
target_include_directories(tools_resource_usage_test PRIVATE ${PROJECT_SOURCE_DIR}/tools/qvsim)
target_link_libraries(tools_resource_usage_test PRIVATE qvsim_service_common)
