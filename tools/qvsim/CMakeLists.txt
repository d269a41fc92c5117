# The user CLI (build/bin/qvsim). It composes the libraries and holds no physics: libs/core and
# libs/physics for propagate/paper, libs/estimation (when present) for the estimation commands.
file(GLOB QVSIM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(qvsim ${QVSIM_CLI_SOURCES})
set_target_properties(qvsim PROPERTIES OUTPUT_NAME qvsim)
target_link_libraries(qvsim PRIVATE qvsim_core qvsim_physics qvsim_warnings)
if(TARGET qvsim_estimation)
  target_link_libraries(qvsim PRIVATE qvsim_estimation)
endif()
# `qvsim paper` runs this plotting script unless --plot-script says otherwise.
target_compile_definitions(qvsim PRIVATE
  QVSIM_PAPER_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/tools/plots/paper_plots.py")
