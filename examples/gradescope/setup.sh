#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder image (Ubuntu). The grader is
# Python 3 standard library only: nothing else to install.
set -euo pipefail
if ! command -v python3 >/dev/null 2>&1; then
  apt-get install -y --no-install-recommends python3
fi
python3 -c 'import sys; assert sys.version_info >= (3, 8), sys.version'
