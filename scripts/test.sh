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
