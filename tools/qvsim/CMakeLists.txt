# The user CLI (build/bin/qvsim): one verb per *_command.cpp, each declaring its flags through
# libs/cli (cli_args.hpp), calling one library function and mapping the result to an exit code.
# The launcher is launch/ (qvsim run), the recording analysis libs/report, the paper
# reproductions libs/experiments.
file(GLOB QVSIM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(qvsim ${QVSIM_CLI_SOURCES})
set_target_properties(qvsim PROPERTIES OUTPUT_NAME qvsim)
target_link_libraries(qvsim PRIVATE qvsim_launch qvsim_report qvsim_experiments qvsim_estimation qvsim_core
                                    qvsim_physics qvsim_bus qvsim_mcap qvsim_process qvsim_service_common
                                    qvsim_recorder_service qvsim_cli qvsim_warnings)
# `qvsim paper` runs this plotting script unless --plot-script says otherwise.
target_compile_definitions(qvsim PRIVATE
  QVSIM_PAPER_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/tools/plots/paper_plots.py")
# `qvsim hosts` runs deploy/hosts/up.sh and down.sh (hosts_command.hpp).
target_compile_definitions(qvsim PRIVATE QVSIM_DEPLOY_DIR="${PROJECT_SOURCE_DIR}/deploy")
target_include_directories(qvsim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
