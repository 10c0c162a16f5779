#!/usr/bin/env bash
# Install what is missing, build with warnings as errors, and run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
# The page's end-to-end tests: playwright-core exactly as tests/web/package-lock.json pins it.
(cd tests/web && npm ci --no-audit --no-fund --loglevel=error)
scripts/build.sh ci
# The request fuzzer (libFuzzer, ASan + UBSan), bounded: SHADELAB_FUZZ_SECONDS (default 60; 0 skips).
if [[ "${SHADELAB_FUZZ_SECONDS:-60}" != 0 ]]; then
  fuzz/run.sh "${SHADELAB_FUZZ_SECONDS:-60}" 2>&1 | tail -n 60
fi
ctest --preset ci "$@"
# Then the sanitizer runs, each from a tree that builds only the tests it runs (target
# sanitize_tests; Debug at -O1, so the SHADELAB_DCHECKs are compiled in): tsan, the server, queue,
# job-store and thread-pool tests under ThreadSanitizer (label tsan), by default; asan-ubsan, the
# unit and server tests under ASan + UBSan (label asan-ubsan), when asked. SHADELAB_SANITIZERS
# lists them, e.g. "asan-ubsan tsan", or "" for none: compiled cold, asan-ubsan costs more than
# the 30 minutes of CI on 2 cores leave (the README has the figures).
for preset in ${SHADELAB_SANITIZERS-tsan}; do
  scripts/build.sh "$preset" sanitize_tests
  ctest --preset "$preset"
done
