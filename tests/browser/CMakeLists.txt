# The console in a real browser: tests/browser/console_e2e.mjs drives Debian's chromium with
# puppeteer-core (installed into tests/browser/node_modules by scripts/setup.sh). It runs in the
# Release pass only: "Slow." in its name keeps it out of the sanitizer pass (scripts/test.sh).
find_program(FRAS_NODE node REQUIRED)
add_test(NAME BrowserSlow.ConsoleEndToEnd
         COMMAND ${FRAS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/console_e2e.mjs $<TARGET_FILE:fras_app> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(BrowserSlow.ConsoleEndToEnd PROPERTIES LABELS browser TIMEOUT 180)
