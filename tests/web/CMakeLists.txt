# The playground page end to end (label `web`): Playwright (playwright-core, pinned in
# tests/web/package-lock.json) drives Debian's Chromium headless against a real `shadelab serve`
# that the test starts on an ephemeral loopback port. Needs Node.js >= 20, `npm ci` in tests/web
# (scripts/test.sh runs it) and /usr/bin/chromium (scripts/install-deps.sh). Screenshots of every
# panel are kept in build/<preset>/tests/web/screenshots.
find_program(SHADELAB_NODE node)
set(SHADELAB_CHROMIUM /usr/bin/chromium CACHE FILEPATH "Chromium that the page's tests drive")
set(_screens ${CMAKE_CURRENT_BINARY_DIR}/screenshots)

if(SHADELAB_NODE)
  add_test(NAME web.playground
    COMMAND ${SHADELAB_NODE} --test --test-concurrency=1 ${CMAKE_CURRENT_SOURCE_DIR}/playground.test.mjs)
else()
  add_test(NAME web.playground
    COMMAND sh -c "echo 'web.playground: node (>= 20) not found; install Node.js and run npm ci in tests/web'; exit 1")
endif()
set_tests_properties(web.playground PROPERTIES LABELS web TIMEOUT 300 PROCESSORS 2
  ENVIRONMENT "SHADELAB_BIN=$<TARGET_FILE:shadelab>;SHADELAB_WEB_ARTIFACTS=${_screens};SHADELAB_CHROMIUM=${SHADELAB_CHROMIUM}")
