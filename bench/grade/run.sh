#!/usr/bin/env bash
# Grading benchmark: a class with a variant per student, the sample mistakes mixed in, graded by
# examples/grade.py against a `shadelab serve` on this machine. Only the grading run is timed
# (/usr/bin/time); making the class is not.
#   bench/grade/run.sh [STUDENTS (10000)] [JOBS (8)] [PROCESSES (2)]
#   SHADELAB=path/to/shadelab chooses the binary, ASSIGNMENT=file the assignment,
#   SERVE_ARGS="..." extra options of `shadelab serve` (e.g. SERVE_ARGS="--cache-bytes 0").
set -euo pipefail
cd "$(dirname "$0")/../.."
students=${1:-10000}
jobs=${2:-8}
processes=${3:-2}
shadelab=${SHADELAB:-}
if [[ -z "$shadelab" ]]; then
  for candidate in build/release/server/shadelab build/ci/server/shadelab; do
    [[ -x "$candidate" ]] && { shadelab=$candidate; break; }
  done
fi
[[ -x "$shadelab" ]] || { echo "run.sh: build shadelab first (scripts/build.sh release shadelab)" >&2; exit 1; }
assignment=${ASSIGNMENT:-examples/assignment_variants.json}
tmp=$(mktemp -d /tmp/shadelab-grade-bench.XXXXXX)

read -r -a serve_args <<<"${SERVE_ARGS:-}"
coproc SERVER { exec "$shadelab" serve --port 0 --no-access-log "${serve_args[@]}" 2>"$tmp/server.err"; }
server_pid=$SERVER_PID
trap 'kill "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true; rm -rf "$tmp"' EXIT
read -r listening <&"${SERVER[0]}"
port=$(python3 -c 'import json, sys; print(json.loads(sys.argv[1])["port"])' "$listening")
url="http://127.0.0.1:$port"
echo "run.sh: $shadelab serve ${SERVE_ARGS:-} at $url; making $students students (not timed)"
python3 bench/grade/make_class.py --url "$url" --shadelab "$shadelab" --assignment "$assignment" \
  --students "$students" --out "$tmp/class"

# CPU seconds of the server (utime + stime in clock ticks, /proc/PID/stat fields 14 and 15).
server_cpu() { awk -v hz="$(getconf CLK_TCK)" '{printf "%.2f", ($14 + $15) / hz}' "/proc/$server_pid/stat"; }
echo "run.sh: grading with --jobs $jobs --processes $processes (load average before: $(cut -d' ' -f1-3 /proc/loadavg))"
before=$(server_cpu)
/usr/bin/time -f "run.sh: %e s wall, %U s user, %S s sys (the client), %M KiB max RSS" \
  python3 examples/grade.py --url "$url" --assignment "$assignment" \
  --submissions "$tmp/class" --out "$tmp/out" --jobs "$jobs" --processes "$processes" --quiet
after=$(server_cpu)
echo "run.sh: the server used $(python3 -c "print(f'{$after - $before:.2f}')") s of CPU; load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$tmp/out/summary.csv" <<'PY'
import collections, csv, sys
rows = list(csv.DictReader(open(sys.argv[1], encoding="utf-8")))
totals = collections.Counter(r["score"] for r in rows)
print(f"run.sh: {len(rows)} students graded; totals: " +
      ", ".join(f"{k}: {v}" for k, v in sorted(totals.items(), key=lambda kv: -kv[1])[:8]))
PY
