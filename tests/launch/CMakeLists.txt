# The launcher's parts, without starting a run.
qvsim_add_tests(LIBS qvsim_launch)
# run_control_test also runs the real build/bin/qvsim (qvsim fault against an ended run).
target_compile_definitions(launch_run_control_test PRIVATE QVSIM_BINARY="$<TARGET_FILE:qvsim>")
add_dependencies(launch_run_control_test qvsim)
# net_faults_test makes its hosts with the repository's deploy/hosts scripts.
target_compile_definitions(launch_net_faults_test PRIVATE QVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# launcher_test runs the launcher in its own process with the service binaries of build/bin.
target_compile_definitions(launch_launcher_test PRIVATE QVSIM_BIN_DIR="$<TARGET_FILE_DIR:qvsim>")
add_dependencies(launch_launcher_test qvsim qvsim-dynamics qvsim-sensors qvsim-estimator qvsim-controller qvsim-recorder)
