qvsim_add_tests(LIBS qvsim_core qvsim_physics)
# sim_scenario_test loads every shipped scenario.
target_compile_definitions(core_sim_scenario_test PRIVATE QVSIM_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/scenarios")
