# libs/experiments: the §9C experiment against the spec's table, its summary from synthetic cells; the
# §9A/§9B paper runs on short settings against conservation laws, their summary from made-up runs.
qvsim_add_tests(LIBS qvsim_experiments)
