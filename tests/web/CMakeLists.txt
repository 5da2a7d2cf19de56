# Issue 15: the dashboard in headless Chromium (Debian's chromium, chromium-driver and
# python3-selenium, which scripts/setup.sh installs) against a real daemon and the real engine.
# Screenshots of each page land in the build folder's test-artifacts/dashboard/.
add_test(NAME web.dashboard
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_test.py $<TARGET_FILE:pdsfem>
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test-artifacts/dashboard)
set_tests_properties(web.dashboard PROPERTIES TIMEOUT 900)
