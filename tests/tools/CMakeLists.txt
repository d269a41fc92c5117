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
# report_command_test writes synthetic recordings with tests/support/report_recordings.hpp.
target_link_libraries(tools_report_command_test PRIVATE qvsim_report)
# mcap_command_test builds its files with libs/mcap (tests/mcap/mcap_test_support.hpp).
target_link_libraries(tools_mcap_command_test PRIVATE qvsim_mcap)
# replay_command_test receives the replay on a Fast DDS bus of its own (run it in a network
# namespace, as tools/test.sh runs every test).
target_link_libraries(tools_replay_command_test PRIVATE qvsim_bus qvsim_mcap)
