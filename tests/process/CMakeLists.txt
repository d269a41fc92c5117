# libs/process: real child processes of standard tools (sh, cat, readlink), no DDS.
qvsim_add_tests(LIBS qvsim_process)
