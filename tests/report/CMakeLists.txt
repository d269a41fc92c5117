# libs/report on synthetic recordings with analytic answers (tests/support/report_recordings.hpp).
qvsim_add_tests(LIBS qvsim_report)
