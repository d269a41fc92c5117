# The whole pipeline: these tests run the real `qvsim run` (which starts build/bin/qvsim-<service>)
# and read its summary.json. They get the qvsim path at compile time and are built after it and the
# service binaries.
qvsim_add_tests(LIBS qvsim_core qvsim_bus qvsim_mcap)
file(GLOB system_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${system_tests})
  get_filename_component(name ${src} NAME_WE)
  target_compile_definitions(system_${name} PRIVATE QVSIM_BINARY="$<TARGET_FILE:qvsim>"
                                                    QVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(system_${name} qvsim qvsim-dynamics qvsim-sensors qvsim-estimator qvsim-controller
                   qvsim-recorder)
endforeach()
# The recording tests decode run.mcap with Foxglove's libraries too (tests/mcap/node).
find_program(QVSIM_NODE_EXECUTABLE node)
if(NOT QVSIM_NODE_EXECUTABLE)
  set(QVSIM_NODE_EXECUTABLE "")
endif()
foreach(node_test system_recording_test system_compressed_recording_test)
  target_compile_definitions(${node_test} PRIVATE QVSIM_NODE_EXECUTABLE="${QVSIM_NODE_EXECUTABLE}"
                                                  QVSIM_MCAP_NODE_DIR="${PROJECT_SOURCE_DIR}/tests/mcap/node")
endforeach()
# The lockstep campaign test judges the runs from their recordings with libs/report.
target_link_libraries(system_lockstep_campaign_test PRIVATE qvsim_report)
# The fault tests judge each fault's recovery from the recording too (report/fault_recovery.hpp).
target_link_libraries(system_faults_test PRIVATE qvsim_report)
# The CubeSat runs are judged from their recordings (report/figures.hpp).
target_link_libraries(system_cubesat_run_test PRIVATE qvsim_report)
