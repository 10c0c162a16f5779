#!/usr/bin/env bash
# The main job: install what is missing, build, and run the server on its embedded default
# configuration (127.0.0.1:8080). Extra arguments go to `shadelab serve`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh release shadelab
cat <<'TXT'
shadelab is starting on http://127.0.0.1:8080 — try, from another terminal:
  curl -s -X POST http://127.0.0.1:8080/v1/fill -H 'Content-Type: application/json' \
       -d @examples/fill/triangle.json -o triangle.png
TXT
exec build/release/server/shadelab serve "$@"
