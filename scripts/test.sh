#!/usr/bin/env bash
# Install what is missing, build with warnings as errors, and run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
# The page's end-to-end tests: playwright-core exactly as tests/web/package-lock.json pins it.
(cd tests/web && npm ci --no-audit --no-fund --loglevel=error)
scripts/build.sh ci
# The request fuzzer (libFuzzer, ASan + UBSan), bounded: SHADELAB_FUZZ_SECONDS (default 60; 0 skips).
# It builds in the asan-ubsan tree (clang 16), whose core and api objects the asan-ubsan tests reuse.
if [[ "${SHADELAB_FUZZ_SECONDS:-60}" != 0 ]]; then
  fuzz/run.sh "${SHADELAB_FUZZ_SECONDS:-60}" 2>&1 | tail -n 60
fi
ctest --preset ci "$@"
# Then the sanitizer runs, each from a tree that builds only the tests it runs (target
# sanitize_tests; Debug at -O1, so the SHADELAB_DCHECKs are compiled in): asan-ubsan, every unit
# and server test under ASan + UBSan (label asan-ubsan), and tsan, the server, queue, job-store
# and thread-pool tests under ThreadSanitizer (label tsan). SHADELAB_SANITIZERS lists them
# (default both; "" for none). The README has what each costs.
for preset in ${SHADELAB_SANITIZERS-asan-ubsan tsan}; do
  scripts/build.sh "$preset" sanitize_tests
  ctest --preset "$preset"
done
