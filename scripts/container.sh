#!/usr/bin/env bash
# Builds the container image with podman and checks it for real: it runs as uid 10001, answers
# /healthz, renders the committed sphere byte for byte, and exits 0 on SIGTERM. Prints the
# image size, the build time, and what each runtime package would add to the image.
#
#   scripts/container.sh            # build (base image first if missing), check, report
#   SHADELAB_IMAGE=shadelab:dev scripts/container.sh
#
# No image registry is reachable here: the base image is made from Debian's packages
# (mmdebstrap --variant=minbase bookworm) and tagged debian:12, docker.io/library/debian:12
# and :12-slim. podman runs with the runc runtime, the cgroupfs cgroup manager, no default
# ulimits (a containers.conf of its own, through CONTAINERS_CONF) and the host network for the
# build's package downloads.
set -euo pipefail
cd "$(dirname "$0")/.."
image=${SHADELAB_IMAGE:-shadelab:latest}
work=$(mktemp -d /tmp/shadelab-container.XXXXXX)
cid=
cleanup() {
  if [[ -n "$cid" ]]; then podman "${pflags[@]}" rm -f "$cid" >/dev/null 2>&1 || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

for tool in podman runc mmdebstrap; do
  command -v "$tool" >/dev/null || { echo "container.sh: needs $tool (apt-get install podman runc mmdebstrap)"; exit 2; }
done
cat >"$work/containers.conf" <<'CONF'
[containers]
default_ulimits = []
[engine]
cgroup_manager = "cgroupfs"
CONF
export CONTAINERS_CONF="$work/containers.conf"
pflags=(--runtime /usr/sbin/runc --cgroup-manager cgroupfs)

if ! podman "${pflags[@]}" image exists docker.io/library/debian:12-slim; then
  echo "container.sh: making the base image with mmdebstrap (minbase bookworm)"
  t=$(date +%s)
  mmdebstrap --variant=minbase bookworm - | podman "${pflags[@]}" import - debian:12
  podman "${pflags[@]}" tag debian:12 docker.io/library/debian:12 docker.io/library/debian:12-slim
  echo "container.sh: base image in $(( $(date +%s) - t )) s"
fi

echo "container.sh: building $image"
t=$(date +%s)
log=${SHADELAB_BUILD_LOG:-/tmp/shadelab-container-build.log}
podman "${pflags[@]}" build --network host -f docker/Dockerfile -t "$image" . >"$log" 2>&1 || {
  tail -n 40 "$log"; echo "container.sh: the build failed (whole log: $log)"; exit 1; }
grep -E '^(STEP|COMMIT)' "$log" || true
build_s=$(( $(date +%s) - t ))
podman "${pflags[@]}" image exists "$image" || { echo "container.sh: the build failed"; exit 1; }
size=$(podman "${pflags[@]}" image inspect "$image" --format '{{.Size}}')
base=$(podman "${pflags[@]}" image inspect docker.io/library/debian:12-slim --format '{{.Size}}')
echo "container.sh: built in ${build_s} s; image $(( size / 1000000 )) MB (base $(( base / 1000000 )) MB)"

# Run it: user, /healthz, a render byte for byte, SIGTERM -> exit 0. On port 0 of the host
# network: its first line, the listening event, says which port it got, once it listens (no
# port picked beforehand that another process could take, no polling).
cid=$(podman "${pflags[@]}" run -d --network host -e SHADELAB_HOST=127.0.0.1 -e SHADELAB_PORT=0 "$image")
exec {logs}< <(podman "${pflags[@]}" logs -f "$cid" 2>&1)
read -r -t 60 listening <&"$logs" || { echo "container.sh: the container printed nothing within 60 s"; exit 1; }
exec {logs}<&-
port=$(sed -n 's/^{"event":"listening",.*"port":\([0-9]*\).*/\1/p' <<<"$listening")
[[ -n "$port" ]] || { echo "container.sh: its first line is not the listening event: $listening"; exit 1; }
uid=$(podman "${pflags[@]}" exec "$cid" id -u)
health=$(curl -fsS "http://127.0.0.1:$port/healthz")
curl -fsS -X POST "http://127.0.0.1:$port/v1/render" -H 'Content-Type: application/json' \
  --data-binary @examples/render/sphere_phong.json -o "$work/sphere.png"
t=$(date +%s%N)
podman "${pflags[@]}" kill --signal TERM "$cid" >/dev/null
code=$(podman "${pflags[@]}" wait "$cid")
stop_ms=$(( ($(date +%s%N) - t) / 1000000 ))
ok=1
echo "container.sh: uid $uid"; [[ "$uid" == 10001 ]] || ok=0
echo "container.sh: /healthz $health"; [[ "$health" == *'"ok"'* ]] || ok=0
if cmp -s "$work/sphere.png" examples/render/sphere_phong.png; then
  echo "container.sh: sphere_phong.png byte for byte the committed one ($(stat -c %s "$work/sphere.png") bytes)"
else
  echo "container.sh: sphere_phong.png DIFFERS from the committed one"; ok=0
fi
echo "container.sh: SIGTERM -> exit $code in ${stop_ms} ms"; [[ "$code" == 0 ]] || ok=0

# What each package of the plain runtime (apt-get install libopenimageio2.4) would add, from
# the package lists: installed sizes of the dependency closure less what the base image has.
podman "${pflags[@]}" run --rm docker.io/library/debian:12-slim dpkg-query -W -f '${Package}\n' \
  | sed 's/:.*//' | sort -u >"$work/base.txt"
apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks \
  --no-replaces --no-enhances libopenimageio2.4 libhiredis0.14 2>/dev/null \
  | grep -v '^ ' | grep -v '^<' | sed 's/:.*//' | sort -u >"$work/closure.txt"
# One apt-cache call for all of them (a call each reloads the package cache: minutes).
comm -23 "$work/closure.txt" "$work/base.txt" | xargs -r apt-cache show --no-all-versions 2>/dev/null \
  | awk '/^Package:/ {p = $2} /^Installed-Size:/ {print $2, p}' | sort -rn >"$work/sizes.txt"
total_kb=$(awk '{s += $1} END {print s}' "$work/sizes.txt")
echo "container.sh: apt-get install libopenimageio2.4 would add $(wc -l <"$work/sizes.txt") packages, $(( total_kb / 1024 )) MiB installed; the largest:"
head -n 12 "$work/sizes.txt" | awk '{printf "  %7.1f MiB  %s\n", $1 / 1024, $2}'
echo "container.sh: this image copies the binary's ldd closure instead:"
podman "${pflags[@]}" run --rm --entrypoint bash "$image" -c \
  'ldd /usr/local/bin/shadelab | awk "/=> \\// {print \$3}" | xargs -r du -cshL | tail -n1'
[[ $ok == 1 ]] && echo "container.sh: all checks passed" || { echo "container.sh: FAILED"; exit 1; }
