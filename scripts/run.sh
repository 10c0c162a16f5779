#!/usr/bin/env bash
# The main job: install what is missing, build, and run the server on its embedded default
# configuration (127.0.0.1:8080). Extra arguments go to `shadelab serve`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh release shadelab
cat <<'TXT'
shadelab is starting; the next line gives its address and port (default 127.0.0.1:8080).
Try, from another terminal (with the default port):
  curl -s http://127.0.0.1:8080/healthz
  curl -s -X POST http://127.0.0.1:8080/v1/fill -H 'Content-Type: application/json' \
       -d @examples/fill/triangle.json -o triangle.png
Ctrl-C (SIGINT) or SIGTERM lets running work finish, then stops.
TXT
exec build/release/server/shadelab serve "$@"
