# libs/cli: command lines parsed in-process (the qvsim binary's are tests/tools/cli_flags_test.cpp).
qvsim_add_tests(LIBS qvsim_cli)
