# The analysis of a recording (qvsim report, docs/recording.md): reads run.mcap, decodes the topics
# and computes the figures, tables and summary. No services, no launcher.
find_package(fmt REQUIRED)  # the tables and summary.md are formatted with fmt
file(GLOB report_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qvsim_report ${report_sources})
target_include_directories(qvsim_report PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(qvsim_report PUBLIC qvsim_bus qvsim_mcap qvsim_physics qvsim_core PRIVATE fmt::fmt qvsim_warnings)
