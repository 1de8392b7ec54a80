# The dashboard in headless Chromium against a real tapsim-server, worker and
# CLI (dashboard_test.py, Python's standard library only). Screenshots go to
# <build>/browser/. Skipped (exit 77) where Debian's chromium is not installed.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME browser.dashboard
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_test.py
    --server-bin $<TARGET_FILE:tapsim-server>
    --worker-bin $<TARGET_FILE:tapsim-worker>
    --cli-bin $<TARGET_FILE:tapsim>
    --out ${CMAKE_BINARY_DIR}/browser)
set_tests_properties(browser.dashboard PROPERTIES
  LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)

# Issue 20: the runs table's links to reports and the run page's paper panel,
# on the fixture report tests/fixtures/reports/demo (report_panel_test.py;
# no worker, so it takes seconds).
add_test(NAME browser.report_panel
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/report_panel_test.py
    --server-bin $<TARGET_FILE:tapsim-server>
    --cli-bin $<TARGET_FILE:tapsim>
    --fixture ${PROJECT_SOURCE_DIR}/tests/fixtures/reports/demo
    --out ${CMAKE_BINARY_DIR}/browser)
set_tests_properties(browser.report_panel PROPERTIES
  LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)
