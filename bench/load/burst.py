#!/usr/bin/env python3
"""A burst of maximal renders against `shadelab serve` on 127.0.0.1, bounded in count and time.

While N maximal renders (4096 x 4096, a sphere of 1400 segments: 980,000 faces) arrive at once,
each on its own connection, it measures from outside:
- GET /healthz latency, every 10 ms on one keep-alive connection (a liveness probe);
- POST /v1/jobs time to its answer (202 or 503) for another maximal render, every 100 ms;
- the server's RSS (VmRSS, sampled every 20 ms) and peak (VmHWM);
- the status of every render: each must be 200 or 503 (no 504: nothing waits behind admitted
  work it cannot outrun).

Usage: bench/load/burst.py [--exe build/release/server/shadelab] [--renders 20]
                           [--seconds 120] [-- extra serve flags]
Prints one Markdown table. Needs only python3.
"""

import argparse
import http.client
import json
import os
import statistics
import subprocess
import sys
import threading
import time

RENDER = json.dumps({
    "width": 4096, "height": 4096,
    "lights": [{"type": "point", "position": [5, 5, 5]}],
    "objects": [{"type": "sphere", "segments": 1400}],
}).encode()


def percentile(values, p):
    if not values:
        return float("nan")
    s = sorted(values)
    return s[min(len(s) - 1, int(round(p / 100.0 * (len(s) - 1))))]


def rss_kib(pid, key):
    with open(f"/proc/{pid}/status", encoding="ascii") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1])
    return 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", default="build/release/server/shadelab")
    ap.add_argument("--renders", type=int, default=20)
    ap.add_argument("--seconds", type=float, default=120)
    ap.add_argument("serve_args", nargs="*")
    args = ap.parse_args()

    server = subprocess.Popen([args.exe, "serve", "--port", "0", "--no-access-log"] +
                              args.serve_args, stdout=subprocess.PIPE)
    port = json.loads(server.stdout.readline())["port"]
    stop = threading.Event()
    deadline = time.monotonic() + args.seconds
    health, submits, rss = [], [], []
    render_status, submit_status = {}, {}
    lock = threading.Lock()

    def probe_health():
        c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
        while not stop.is_set():
            t = time.perf_counter()
            c.request("GET", "/healthz")
            r = c.getresponse()
            r.read()
            health.append((time.perf_counter() - t) * 1000)
            time.sleep(0.01)

    def probe_submit():
        burst_sent.wait()  # the burst first: every render's request is written
        while not stop.is_set():
            c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
            body = json.dumps({"kind": "render", "request": json.loads(RENDER)}).encode()
            t = time.perf_counter()
            c.request("POST", "/v1/jobs", body=body, headers={"Content-Type": "application/json"})
            r = c.getresponse()
            r.read()
            submits.append((time.perf_counter() - t) * 1000)
            with lock:
                submit_status[r.status] = submit_status.get(r.status, 0) + 1
            c.close()
            time.sleep(0.1)

    def sample_rss():
        while not stop.is_set():
            rss.append(rss_kib(server.pid, "VmRSS"))
            time.sleep(0.02)

    def render():
        c = http.client.HTTPConnection("127.0.0.1", port, timeout=args.seconds)
        try:
            try:
                c.request("POST", "/v1/render", body=RENDER,
                          headers={"Content-Type": "application/json"})
            finally:
                sent.release()
            r = c.getresponse()
            r.read()
            status = r.status
        except OSError as e:
            status = type(e).__name__
        with lock:
            render_status[status] = render_status.get(status, 0) + 1

    # Set once every render of the burst has written its request (or failed to): the job probe
    # waits on it, not on a fixed delay.
    burst_sent = threading.Event()
    sent = threading.Semaphore(0)

    def admitted_bytes():
        c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
        c.request("GET", "/metrics")
        text = c.getresponse().read().decode()
        c.close()
        for line in text.splitlines():
            if line.startswith("shadelab_memory_admitted_bytes "):
                return float(line.split()[1])
        return 0.0

    probes = [threading.Thread(target=f) for f in (probe_health, probe_submit, sample_rss)]
    for t in probes:
        t.start()
    time.sleep(0.3)  # the probes' baseline
    start = time.perf_counter()
    renders = [threading.Thread(target=render) for _ in range(args.renders)]
    for t in renders:
        t.start()
    for _ in renders:
        sent.acquire()
    burst_sent.set()
    for t in renders:
        t.join(max(0.0, deadline - time.monotonic()))
    burst_s = time.perf_counter() - start
    # Probe on until the admitted work (a job the probe got in included) has run.
    while admitted_bytes() > 0 and time.monotonic() < deadline:
        time.sleep(0.2)
    stop.set()
    for t in probes:
        t.join()
    peak = rss_kib(server.pid, "VmHWM")
    server.terminate()
    server.wait(timeout=60)

    print(f"{args.renders} renders of 4096x4096, 980,000 faces at once; "
          f"`shadelab serve {' '.join(args.serve_args)}`, {os.cpu_count()} cores; "
          f"renders answered within {burst_s:.1f} s, probed {time.perf_counter() - start:.1f} s; "
          f"{time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())}")
    print()
    print("| measure | n | p50 | p99 | max |")
    print("|---|---:|---:|---:|---:|")
    print(f"| GET /healthz, ms | {len(health)} | {percentile(health, 50):.2f} | "
          f"{percentile(health, 99):.2f} | {max(health):.2f} |")
    print(f"| POST /v1/jobs (maximal render) to its answer, ms | {len(submits)} | "
          f"{percentile(submits, 50):.2f} | {percentile(submits, 99):.2f} | {max(submits):.2f} |")
    print(f"| server RSS, MiB | {len(rss)} | {statistics.median(rss) / 1024:.0f} | "
          f"{percentile(rss, 99) / 1024:.0f} | {max(rss) / 1024:.0f} (VmHWM {peak / 1024:.0f}) |")
    print()
    print(f"renders by status: {dict(sorted(render_status.items(), key=str))}; "
          f"job submissions by status: {dict(sorted(submit_status.items(), key=str))}")
    bad = {k: v for k, v in render_status.items() if k not in (200, 503)}
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
