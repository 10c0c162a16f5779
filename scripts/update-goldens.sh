#!/usr/bin/env bash
# Regenerates every golden image (examples/fill/*.png and examples/render/*.png that a request
# beside them makes) by running the golden tests with SHADELAB_UPDATE_GOLDENS=1, then redraws the
# two plots (scripts/make-plots.sh). Only for an intended change of the pictures: review them,
# and commit them in a commit of their own. Usage: scripts/update-goldens.sh [PRESET] (default: ci)
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-ci}
scripts/build.sh "$preset" golden_test make_plots
SHADELAB_UPDATE_GOLDENS=1 "build/$preset/tests/golden/golden_test" --gtest_brief=1
"build/$preset/examples/make_plots" examples/render
git status --short examples/
