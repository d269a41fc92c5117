qvsim_add_tests(LIBS qvsim_mcap)

# Independent check with Foxglove's own MCAP reader (@mcap/core, run by Node): needs `node` at
# configure time and `npm ci` run in tests/mcap/node; the test skips, saying which is missing,
# otherwise.
find_program(QVSIM_NODE_EXECUTABLE node)
if(NOT QVSIM_NODE_EXECUTABLE)
  set(QVSIM_NODE_EXECUTABLE "")
endif()
target_compile_definitions(mcap_node_mcap_core_test PRIVATE QVSIM_NODE_EXECUTABLE="${QVSIM_NODE_EXECUTABLE}"
                                                            QVSIM_MCAP_NODE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/node")
