# The launcher's parts, without starting a run.
qvsim_add_tests(LIBS qvsim_launch)
