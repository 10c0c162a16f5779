#!/usr/bin/env python3
"""A burst of maximal renders against `shadelab serve` on 127.0.0.1, bounded in count and time.

While N maximal renders (4096 x 4096, a sphere of 1400 segments: 980,000 faces) arrive at once,
each on its own connection, it measures from outside:
- GET /healthz latency, every 10 ms on one keep-alive connection (a liveness probe);
- POST /v1/jobs time to its answer (202 or 503) for another maximal render, every
  `--job-interval-ms` (20), each on a new connection (the time includes the TCP connect); waves
  go on past `--waves` until the job probe has `--min-job-probes` answers (200, so that its p99
  is not its maximum), at most `--max-waves` (40) and `--seconds`;
- the server's RSS (VmRSS, sampled every 20 ms) and peak (VmHWM);
- the status of every render: each must be 200 or 503 (no 504: nothing waits behind admitted
  work it cannot outrun).

Usage: bench/load/burst.py [--exe build/release/server/shadelab] [--renders 20]
                           [--seconds 120] [--waves 1] [--min-job-probes 200] [--max-waves 40]
                           [--job-interval-ms 20] [--control] [--goals] [--rss-margin-mib 160]
                           [--json FILE] [-- extra serve flags]
Prints one Markdown table. Needs only python3. `--goals` adds a line per goal (met or not) and
makes the exit status 1 when one is missed: /healthz max <= 100 ms and p99 <= 50 ms, the job
submission's p99 <= 5 ms, the peak RSS (VmHWM) <= the memory budget (read from /metrics) plus
`--rss-margin-mib`, and every render 200 or 503. `--json FILE` writes the figures as one JSON
object (for the median of several runs), with the load average at the start and the end.
`--control` then runs the job probe alone, for as many answers, against a second server whose
1 MiB budget refuses every maximal render (413): the probe's tail with nothing rendering.

The two probes run in processes of their own (one interpreter lock each), not beside the 70
render threads of this one, so their figures are the server's latency plus a single client's
cost, not the wait for this process's lock. The server's own histogram of POST /v1/jobs (from
its /metrics: header read to answer written) is printed beside them.
"""

import argparse
import http.client
import json
import multiprocessing
import multiprocessing.connection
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
    ap.add_argument("--waves", type=int, default=1,
                    help="bursts one after the other (each once the previous one is answered)")
    ap.add_argument("--min-job-probes", type=int, default=200,
                    help="more waves until the job probe has this many answers")
    ap.add_argument("--max-waves", type=int, default=40, help="at most this many waves in all")
    ap.add_argument("--job-interval-ms", type=float, default=20,
                    help="pause between two job submissions of the probe")
    ap.add_argument("--control", action="store_true",
                    help="after the burst, the same job probe against a server that renders "
                         "nothing (a 1 MiB budget: every job 413), for as many answers")
    ap.add_argument("--goals", action="store_true", help="check the goals (exit 1 on a miss)")
    ap.add_argument("--rss-margin-mib", type=float, default=160,
                    help="RSS allowed over the memory budget (the mapped libraries, the stacks)")
    ap.add_argument("--json", help="write the figures to this file as JSON")
    ap.add_argument("serve_args", nargs="*")
    args = ap.parse_args()

    load_before = os.getloadavg()
    server = subprocess.Popen([args.exe, "serve", "--port", "0", "--no-access-log"] +
                              args.serve_args, stdout=subprocess.PIPE)
    port = json.loads(server.stdout.readline())["port"]
    budget_bytes = metric_value(port, "shadelab_memory_budget_bytes")
    # The probes run in processes of their own (spawned: no copy of this one's threads), paced
    # by waiting on `stop` (a probe ends at once when it is set); `started` holds the job probe
    # back until the first wave is written, `baseline` is set after the first 30 /healthz answers.
    mp = multiprocessing.get_context("spawn")
    stop, started, baseline = mp.Event(), mp.Event(), mp.Event()
    job_answers = mp.Value("i", 0)  # answers the job probe has had so far
    deadline = time.monotonic() + args.seconds
    rss = []
    render_status = {}
    lock = threading.Lock()
    probes = []
    for path, interval_s, gate, counter in (
            ("/healthz", 0.01, None, None),
            ("/v1/jobs", args.job_interval_ms / 1000.0, started, job_answers)):
        receiver, sender = mp.Pipe(duplex=False)
        proc = mp.Process(target=probe,
                          args=(port, path, interval_s, gate, stop, baseline, sender, counter))
        proc.start()
        sender.close()
        probes.append((proc, receiver))

    def sample_rss():
        while True:
            rss.append(rss_kib(server.pid, "VmRSS"))
            if stop.wait(0.02):
                return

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

    sent = threading.Semaphore(0)  # one release per render whose request is written (or failed)

    sampler = threading.Thread(target=sample_rss)
    sampler.start()
    # The probes' baseline: 30 answers of /healthz before the first render (or a probe that died).
    while not baseline.wait(0.1):
        if any(not proc.is_alive() for proc, _ in probes):
            break
    start = time.perf_counter()
    waves = 0
    while time.monotonic() < deadline and (
            waves < max(1, args.waves) or
            (job_answers.value < args.min_job_probes and waves < args.max_waves)):
        run_wave(render, args.renders, started, sent, deadline)
        waves += 1
    burst_s = time.perf_counter() - start
    # Probe on until the admitted work (a job the probe got in included) has run. The server
    # tells idleness only through its gauge, so it is read every 200 ms; a probe process that
    # ends (the server gone) ends the wait at once.
    sentinels = [proc.sentinel for proc, _ in probes]
    while admitted_bytes(port) > 0 and time.monotonic() < deadline:
        if multiprocessing.connection.wait(sentinels, timeout=0.2):
            break
    stop.set()
    sampler.join()
    results = []
    for proc, receiver in probes:
        try:
            results.append(receiver.recv())  # a blocking read: the probe sends once it stops
        except EOFError:  # the probe died without sending
            results.append({"ms": [], "status": {}, "error": "no result"})
        proc.join()
    health, submits = results[0]["ms"], results[1]["ms"]
    submit_status = results[1]["status"]
    server_jobs = jobs_histogram(port)
    peak = rss_kib(server.pid, "VmHWM")
    server.terminate()
    server.wait(timeout=60)
    control = run_control(args, mp, len(submits)) if args.control else None

    print(f"{waves} x {args.renders} renders of 4096x4096, 980,000 faces at once; "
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
    if control is not None:
        c = control["ms"]
        print(f"| the same, control: nothing renders (every job 413), ms | {len(c)} | "
              f"{percentile(c, 50):.2f} | {percentile(c, 99):.2f} | {max(c, default=0):.2f} |")
    print(f"| server RSS, MiB | {len(rss)} | {statistics.median(rss) / 1024:.0f} | "
          f"{percentile(rss, 99) / 1024:.0f} | {max(rss) / 1024:.0f} (VmHWM {peak / 1024:.0f}) |")
    print()
    print(f"renders by status: {dict(sorted(render_status.items(), key=str))}; "
          f"job submissions by status: {dict(sorted(submit_status.items(), key=str))}")
    if server_jobs:
        print(f"server's own POST /v1/jobs time (its /metrics histogram, header read to answer "
              f"written): {server_jobs['count']} requests, "
              + ", ".join(f"{v} <= {le} ms" for le, v in server_jobs["le_ms"].items()))
    for r, name in zip(results, ("/healthz", "/v1/jobs")):
        if r.get("error"):
            print(f"probe {name} ended early: {r['error']}")
    bad = {k: v for k, v in render_status.items() if k not in (200, 503)}
    figures = {
        "renders": args.renders, "waves": waves, "serve_args": args.serve_args,
        "job_interval_ms": args.job_interval_ms,
        "utc": time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime()),
        "loadavg_start": load_before[0], "loadavg_end": os.getloadavg()[0],
        "burst_s": burst_s,
        "healthz_ms": summary(health), "jobs_ms": summary(submits),
        "control_jobs_ms": summary(control["ms"]) if control else None,
        "rss_mib_p50": statistics.median(rss) / 1024 if rss else None,
        "vmhwm_mib": peak / 1024, "budget_mib": budget_bytes / 2**20,
        "render_status": {str(k): v for k, v in render_status.items()},
        "job_status": {str(k): v for k, v in submit_status.items()},
        "probe": "separate processes",
        "server_jobs_histogram": server_jobs,
        "probe_errors": [r["error"] for r in results if r.get("error")],
    }
    missed = check_goals(figures, args.rss_margin_mib, bad) if args.goals else []
    if args.json:
        figures["goals_missed"] = missed
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(figures, f, indent=1)
    return 1 if bad or missed else 0


def run_wave(render, count, started, sent, deadline):
    """Sends `count` renders at once, each on its own connection, and waits for their answers;
    `started` is set once every request of the wave is written (the renders release `sent`)."""
    renders = [threading.Thread(target=render) for _ in range(count)]
    for t in renders:
        t.start()
    for _ in renders:
        sent.acquire()
    started.set()
    for t in renders:
        t.join(max(0.0, deadline - time.monotonic()))


def run_control(args, mp, answers):
    """The job probe alone, for `answers` answers (at least --min-job-probes), against a second
    server whose 1 MiB budget refuses every maximal render (413): the same parsing, validation
    and estimate on its I/O thread, nothing rendering. What the probe's tail is on this machine
    in the same minutes without the burst."""
    flags = [a for a in args.serve_args if not a.startswith("--memory-budget")]
    server = subprocess.Popen([args.exe, "serve", "--port", "0", "--no-access-log"] + flags +
                              ["--memory-budget", "1048576"], stdout=subprocess.PIPE)
    try:
        port = json.loads(server.stdout.readline())["port"]
        stop, baseline = mp.Event(), mp.Event()
        receiver, sender = mp.Pipe(duplex=False)
        proc = mp.Process(target=probe, args=(port, "/v1/jobs", args.job_interval_ms / 1000.0,
                                              None, stop, baseline, sender, None,
                                              max(answers, args.min_job_probes)))
        proc.start()
        sender.close()
        try:
            result = receiver.recv()  # sent when the probe has its answers (or failed)
        except EOFError:
            result = {"ms": [], "status": {}, "error": "no result"}
        proc.join()
        return result
    finally:
        server.terminate()
        server.wait(timeout=60)


def probe(port, path, interval_s, gate, stop, baseline, out, counter=None, max_answers=None):
    """One probe, in a process of its own: GET /healthz on one keep-alive connection, or POST
    /v1/jobs of a maximal render on a new connection each time, every `interval_s` until `stop`
    is set (after `gate`, when given). Sends {"ms": [...], "status": {code: n}} through `out`;
    counts its answers in `counter` (a shared value) when given; ends after `max_answers`."""
    times, status = [], {}
    error = None
    body = json.dumps({"kind": "render", "request": json.loads(RENDER)}).encode()
    if gate is not None:
        while not gate.wait(0.1):
            if stop.is_set():
                break
    c = None
    try:
        while not stop.is_set():
            if c is None:
                c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
            t = time.perf_counter()
            if path == "/v1/jobs":
                c.request("POST", path, body=body, headers={"Content-Type": "application/json"})
            else:
                c.request("GET", path)
            r = c.getresponse()
            r.read()
            times.append((time.perf_counter() - t) * 1000)
            status[r.status] = status.get(r.status, 0) + 1
            if counter is not None:
                with counter.get_lock():
                    counter.value += 1
            if path == "/v1/jobs":
                c.close()
                c = None
            if len(times) == 30:
                baseline.set()
            if max_answers is not None and len(times) >= max_answers:
                break
            if stop.wait(interval_s):
                break
    except OSError as e:
        error = f"{type(e).__name__}: {e}"
    out.send({"ms": times, "status": status, "error": error})
    out.close()


def admitted_bytes(port):
    """The server's admitted work in bytes (its memory gauge)."""
    return metric_value(port, "shadelab_memory_admitted_bytes")


def jobs_histogram(port):
    """The server's own latency histogram of POST /v1/jobs: count and cumulative counts by
    upper bound in ms (None when absent)."""
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    c.request("GET", "/metrics")
    text = c.getresponse().read().decode()
    c.close()
    le_ms, count = {}, 0
    for line in text.splitlines():
        # The route "/v1/jobs" has one method, POST (a job's own routes are "/v1/jobs/{id}...").
        if not line.startswith("shadelab_http_request_duration_seconds") or \
                'route="/v1/jobs"' not in line:
            continue
        value = float(line.split()[-1])
        if "_bucket{" in line:
            le = line.split('le="')[1].split('"')[0]
            if le != "+Inf":
                le_ms[f"{float(le) * 1000:g}"] = int(value)
        elif "_count{" in line:
            count = int(value)
    return {"count": count, "le_ms": le_ms} if count else None


def metric_value(port, name):
    """One sample of the server's /metrics (0 when absent)."""
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    c.request("GET", "/metrics")
    text = c.getresponse().read().decode()
    c.close()
    for line in text.splitlines():
        if line.startswith(name + " "):
            return float(line.split()[1])
    return 0.0


def summary(values):
    """n, p50, p90, p99 and max of a list of milliseconds."""
    if not values:
        return {"n": 0}
    return {"n": len(values), "p50": percentile(values, 50), "p90": percentile(values, 90),
            "p99": percentile(values, 99), "max": max(values)}


def check_goals(fig, margin_mib, bad):
    """Prints one line per goal of the burst; returns the names of those missed."""
    h, j = fig["healthz_ms"], fig["jobs_ms"]
    limit = fig["budget_mib"] + margin_mib
    goals = [
        ("healthz_max_100ms", h.get("max", 0) <= 100, f"/healthz max {h.get('max', 0):.2f} ms <= 100"),
        ("healthz_p99_50ms", h.get("p99", 0) <= 50, f"/healthz p99 {h.get('p99', 0):.2f} ms <= 50"),
        ("jobs_p99_5ms", j.get("p99", 0) <= 5, f"POST /v1/jobs p99 {j.get('p99', 0):.2f} ms <= 5"),
        ("rss_within_budget", fig["vmhwm_mib"] <= limit,
         f"VmHWM {fig['vmhwm_mib']:.0f} MiB <= budget {fig['budget_mib']:.0f} + "
         f"margin {margin_mib:.0f} MiB"),
        ("renders_200_or_503", not bad, f"renders other than 200/503: {bad or 'none'}"),
    ]
    print()
    missed = []
    for name, ok, text in goals:
        print(f"- goal {'met' if ok else 'MISSED'}: {text}")
        if not ok:
            missed.append(name)
    print(f"- load average {fig['loadavg_start']:.2f} at the start, {fig['loadavg_end']:.2f} at the end "
          f"({os.cpu_count()} cores)")
    return missed


if __name__ == "__main__":
    sys.exit(main())
