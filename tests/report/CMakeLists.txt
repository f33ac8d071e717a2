rekep_add_test(test_report
  SOURCES test_report.cpp
  DEPS rekep::report)
