# The files under deploy/ that tools outside qvsim load, checked against the sources they name
# (the Foxglove layout against idl/qvsim.idl and the bus's topic table), and the layout's user
# script run by Node over a recording (tests/mcap/node: needs `node` at configure time and
# `npm ci` there; fails where CI promises them, skips elsewhere).
qvsim_add_tests(LIBS qvsim_core qvsim_bus qvsim_mcap)
find_program(QVSIM_NODE_EXECUTABLE node)
if(NOT QVSIM_NODE_EXECUTABLE)
  set(QVSIM_NODE_EXECUTABLE "")
endif()
target_compile_definitions(deploy_foxglove_layout_test PRIVATE QVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           QVSIM_NODE_EXECUTABLE="${QVSIM_NODE_EXECUTABLE}"
                           QVSIM_MCAP_NODE_DIR="${PROJECT_SOURCE_DIR}/tests/mcap/node")
