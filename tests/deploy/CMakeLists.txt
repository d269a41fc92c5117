# The files under deploy/ that tools outside qvsim load, checked against the sources they name
# (the Foxglove layout against idl/qvsim.idl and the bus's topic table).
qvsim_add_tests(LIBS qvsim_core qvsim_bus)
target_compile_definitions(deploy_foxglove_layout_test PRIVATE QVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
