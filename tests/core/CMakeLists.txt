qvsim_add_tests(LIBS qvsim_core qvsim_physics)
