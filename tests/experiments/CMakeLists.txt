# libs/experiments: the §9C experiment against the spec's table, its summary from synthetic cells.
qvsim_add_tests(LIBS qvsim_experiments)
