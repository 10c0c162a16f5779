#!/usr/bin/env bash
# Redraws the two plots of examples/render/ (cos_n_plot.png, mach_bands_profile.png) with the
# make_plots generator. Usage: scripts/make-plots.sh [PRESET] (default: ci). Commit the images
# on their own.
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-ci}
scripts/build.sh "$preset" make_plots
"build/$preset/examples/make_plots" examples/render
