#!/usr/bin/env bash
# Installs the Debian packages shadelab needs to build, test and benchmark.
# Idempotent: runs `apt-get update` and `apt-get install` only when something is missing.
# Usage: scripts/install-deps.sh [--runtime | --ship]
#   --runtime: only what the server binary needs at run time
#   --ship:    only what building the server binary needs (the container's builder stage)
set -euo pipefail

build_pkgs=(
  build-essential cmake ninja-build ccache pkg-config git
  libboost-dev            # Boost 1.74 headers: Beast, Asio, Multiprecision
  nlohmann-json3-dev
  zlib1g-dev              # inflate of the scene in GET /v1/render.png and /v1/fill.png
  libopenimageio-dev
  libdeflate-dev libpng-dev   # PNG encoding (libdeflate); libpng reads it back in the tests
  libglm-dev
  libcli11-dev
  libhiredis-dev          # the Redis job backend and cache tier (--redis)
  libgtest-dev libgmock-dev
  libbenchmark-dev
  libosmesa6-dev          # optional: the render benchmark draws the same mesh with Mesa (llvmpipe)
  python3 curl wrk
  python3-jsonschema      # grading tests (platform formats), tests/server/openapi_validate.py
  python3-yaml            # tests/deploy: reads docker/compose.yaml and deploy/kubernetes/
  libjs-katex             # KaTeX (and fonts-katex) compiled into the binary for the page at /
  chromium                # the page's end-to-end tests (tests/web) drive it headless with Playwright
  redis-server nginx      # the loopback fleet test (tests/fleet/)
  clang-16 libclang-rt-16-dev   # libFuzzer + ASan/UBSan for fuzz/ (clang 14 cannot compile <expected>)
)
runtime_pkgs=(libopenimageio2.4 libdeflate0 zlib1g libhiredis0.14 ca-certificates curl)
ship_pkgs=(g++ cmake ninja-build pkg-config libboost-dev nlohmann-json3-dev libopenimageio-dev
           libdeflate-dev zlib1g-dev libjs-katex libglm-dev libcli11-dev libhiredis-dev)

if [[ "${1:-}" == "--runtime" ]]; then
  want=("${runtime_pkgs[@]}")
elif [[ "${1:-}" == "--ship" ]]; then
  want=("${ship_pkgs[@]}")
else
  want=("${build_pkgs[@]}")
  # Node.js and npm run the page's tests (tests/web, playwright-core needs Node >= 20); machines
  # that come with a Node.js keep theirs, others get Debian's.
  if ! command -v node >/dev/null || ! command -v npm >/dev/null; then want+=(nodejs npm); fi
fi

missing=()
for p in "${want[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#want[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
if [[ $(id -u) -ne 0 ]]; then SUDO=sudo; else SUDO=; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
