rekep_add_test(test_report
  SOURCES test_report.cpp
  DEPS rekep::report)
# report.html of a real `rekep run` of the pen task with video, loaded by headless Chromium (check_in_browser.py:
# no console message, the video playable with the run's duration, the plots and stills present, a broken video
# seen as one, report.png written). Labels `integration` (in the default set, so CI runs it: Chromium is in
# scripts/packages.txt) and `browser` (`ctest -L browser` alone; about 35 s: docs/report.md).
if(REKEP_BUILD_APPS)
  add_test(NAME report_in_chromium
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_in_browser.py $<TARGET_FILE:rekep>
                   ${PROJECT_SOURCE_DIR}/tasks/pen ${CMAKE_CURRENT_BINARY_DIR}/report_in_chromium)
  set_tests_properties(report_in_chromium PROPERTIES LABELS "integration;browser" TIMEOUT 900)
endif()
