#!/usr/bin/env bash
# Builds the libFuzzer target in the asan-ubsan tree (clang 16, AddressSanitizer + UBSan, Debug at
# -O1 so the SHADELAB_DCHECKs are on; core and api carry -fsanitize=fuzzer-no-link there, so the
# tree's tests and the fuzzer share their objects) and runs it for a bounded time on a seed corpus
# made from the example requests. Usage: fuzz/run.sh [SECONDS]   (default 60)
#
# Compiler: clang 16 (Debian's clang-16 + libclang-rt-16-dev). libstdc++ 12 declares
# std::expected only when __cpp_concepts >= 202002; clang 16 implements what <expected> needs
# (P0848, conditionally trivial special members) but still reports 201907, so the preset raises
# the macro (CMakePresets.json). Clang 14 cannot compile <expected> at all.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
if ! command -v clang++-16 >/dev/null; then
  echo "fuzz/run.sh: clang++-16 not found (apt-get install clang-16 libclang-rt-16-dev)" >&2
  exit 2
fi
build=build/asan-ubsan
scripts/build.sh asan-ubsan request_fuzz

# Seed corpus: each example request, prefixed with the byte of its kind (render 0, fill 1,
# transform 2, check 3, compare 4).
corpus="$build/corpus"
mkdir -p "$corpus" "$build/artifacts"
i=0
for f in examples/*/*.json; do
  case "$f" in
    *render*) k='\x00' ;; *fill*) k='\x01' ;; *transform*|*problem*) k='\x02' ;;
    *check*) k='\x03' ;; *compare*) k='\x04' ;; *) k='\x01' ;;
  esac
  { printf "$k"; cat "$f"; } > "$corpus/seed_$i"
  i=$((i + 1))
done
printf '\x02{"point":[10,0,10],"rotation":{"axis":"x","angle_deg":60,"through":[5,5,5]}}' > "$corpus/transform"
printf '\x00{"width":16,"height":16,"camera":{"eye":[0,0,5],"target":[0,0,0],"up":[0,1,0]},"objects":[{"type":"sphere","segments":8}],"shading":"phong"}' > "$corpus/render"
# The GET image routes: \x05 render.png / \x06 fill.png with a scene (base64url of zlib), \x07 /
# \x08 with the compressed stream itself.
python3 - "$corpus" <<'PY'
import base64, sys, zlib
render = b'{"width":16,"height":16,"objects":[{"type":"sphere","segments":8}],"shading":"gouraud"}'
fill = b'{"width":16,"height":12,"shapes":[{"contours":[[[2,2],[14,3],[6,11]]]}],"visualize":"steps"}'
for name, byte, body in (("render_png", 5, render), ("fill_png", 6, fill)):
    z = zlib.compress(body, 9)
    open(f"{sys.argv[1]}/{name}", "wb").write(bytes([byte]) + base64.urlsafe_b64encode(z))
    open(f"{sys.argv[1]}/{name}_raw", "wb").write(bytes([byte + 2]) + z)
PY

UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 LSAN_OPTIONS=suppressions=fuzz/lsan.supp \
  "$build/fuzz/request_fuzz" -artifact_prefix="$build/artifacts/" -max_total_time="$seconds" -max_len=4096 -timeout=10 \
  -rss_limit_mb=2048 -print_final_stats=1 "$corpus"
