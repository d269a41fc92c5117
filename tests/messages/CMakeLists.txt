qvsim_add_tests(LIBS qvsim_messages)
