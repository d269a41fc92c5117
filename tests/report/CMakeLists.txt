# libs/report on synthetic recordings with analytic answers (tests/support/report_recordings.hpp) and, for
# what it writes (tables, report.json, summary.md), on a recording built by hand (report_by_hand.hpp).
qvsim_add_tests(LIBS qvsim_report)
# fault_recovery_test reads injection Events that launch::FaultInjector itself writes.
target_link_libraries(report_fault_recovery_test PRIVATE qvsim_launch)
