#!/usr/bin/env bash
# Load benchmark of the built release server with wrk, loopback only, bounded duration:
# GET /healthz, POST /v1/transform (a lecture problem), POST /v1/render (256x256 Phong sphere),
# POST /v1/fill (64x64), and the bare Beast "hello" server as the ceiling, in one run.
# Prints a Markdown table: requests/s, p50, p99, non-2xx, the server's RSS before/after and peak.
#
# Usage: bench/load/run.sh [SECONDS=10] [CONNECTIONS=64] [WRK_THREADS=2]
# Needs: scripts/build.sh release shadelab beast_hello   (done here if missing), wrk.
set -euo pipefail
cd "$(dirname "$0")/../.."
secs=${1:-10}
conns=${2:-64}
wthreads=${3:-2}
bin=build/release/server
[[ -x $bin/shadelab && -x $bin/beast_hello ]] || scripts/build.sh release shadelab beast_hello
# The server's default on up to 8 cores (max(2, cores / 4)); the bare server gets as many.
io_threads=${SHADELAB_IO_THREADS:-2}

port_of() {  # waits for the {"event":"listening",...,"port":N} line in file $1
  for _ in $(seq 100); do
    if [[ -s $1 ]]; then head -1 "$1" | sed -E 's/.*"port":([0-9]+).*/\1/'; return; fi
    sleep 0.05
  done
  echo "no listening line in $1" >&2; exit 1
}
kb() { awk -v k="$1" '$1 == k":" { print $2 }' "/proc/$2/status"; }

tmp=$(mktemp -d)
trap 'kill $spid $hpid $lpid 2>/dev/null || true; rm -rf "$tmp"' EXIT
$bin/shadelab serve --port 0 --no-access-log --io-threads "$io_threads" \
  > "$tmp/server.out" & spid=$!
$bin/beast_hello 0 "$io_threads" > "$tmp/hello.out" & hpid=$!
# The same server with its access log on (the default), the log going to a file.
$bin/shadelab serve --port 0 --io-threads "$io_threads" > "$tmp/logged.out" & lpid=$!
sport=$(port_of "$tmp/server.out")
hport=$(port_of "$tmp/hello.out")
lport=$(port_of "$tmp/logged.out")

echo "Access log off unless the row says so (--no-access-log)."
echo "wrk -t$wthreads -c$conns -d${secs}s --latency; server: shadelab serve --io-threads $io_threads" \
     "--workers $(nproc) (default), $(nproc) cores; $(date -u +%FT%TZ)"
echo
echo "| target | requests/s | p50 | p99 | non-2xx | server RSS before -> after (peak), MiB |"
echo "|---|---:|---:|---:|---:|---|"
run() {  # name pid url [body-file]
  local name=$1 pid=$2 url=$3 body=${4:-}
  local before after peak out
  before=$(kb VmRSS "$pid")
  if [[ -n $body ]]; then
    out=$(BODY_FILE="$body" wrk -t"$wthreads" -c"$conns" -d"${secs}s" --latency \
          -s bench/load/post.lua "$url")
  else
    out=$(wrk -t"$wthreads" -c"$conns" -d"${secs}s" --latency "$url")
  fi
  after=$(kb VmRSS "$pid"); peak=$(kb VmHWM "$pid")
  local rps p50 p99 non2xx errors
  rps=$(awk '/Requests\/sec/ { print $2 }' <<<"$out")
  p50=$(awk '$1 == "50%" { print $2 }' <<<"$out")
  p99=$(awk '$1 == "99%" { print $2 }' <<<"$out")
  non2xx=$(awk '/Non-2xx/ { print $5 }' <<<"$out"); non2xx=${non2xx:-0}
  errors=$(awk '/Socket errors/ { print $0 }' <<<"$out")
  printf '| %s | %s | %s | %s | %s%s | %.1f -> %.1f (%.1f) |\n' "$name" "$rps" "$p50" "$p99" \
    "$non2xx" "${errors:+ ($errors)}" "$(bc -l <<<"$before/1024")" "$(bc -l <<<"$after/1024")" \
    "$(bc -l <<<"$peak/1024")"
}
run "bare Beast hello (ceiling)" "$hpid" "http://127.0.0.1:$hport/"
run "GET /healthz" "$spid" "http://127.0.0.1:$sport/healthz"
run "GET /healthz, access log on (to a file)" "$lpid" "http://127.0.0.1:$lport/healthz"
run "POST /v1/transform (lecture problem)" "$spid" "http://127.0.0.1:$sport/v1/transform" \
  bench/load/transform_lecture.json
run "POST /v1/fill 64x64" "$spid" "http://127.0.0.1:$sport/v1/fill" bench/load/fill_64.json
run "POST /v1/render 256x256 Phong sphere" "$spid" "http://127.0.0.1:$sport/v1/render" \
  bench/load/render_sphere_256.json
