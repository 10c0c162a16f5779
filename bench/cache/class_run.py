#!/usr/bin/env python3
"""Grading a class with and without the result cache: the same grading run (examples/grade.py,
the sample assignment) against a fresh `shadelab serve` with the cache on (the default) and off
(--cache-bytes 0), timed; the cache's hits and misses read from /metrics.

    python3 bench/cache/class_run.py --shadelab build/ci/server/shadelab --students 2
    python3 bench/cache/class_run.py --shadelab build/ci/server/shadelab --students 1000

--students 2 grades examples/submissions as it is (the sample class). More students are made
from its two by changing one pixel of every PNG by 1/255 (within every tolerance), so that no
two students' files are the same bytes and only the references can be shared.
"""

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
# The PNG reader and the one-pixel nudge of the 10,000-student benchmark (bench/grade).
sys.path.insert(0, os.path.join(ROOT, "bench", "grade"))
import make_class as grade_class  # noqa: E402


def make_class(students, out):
    sample = os.path.join(ROOT, "examples", "submissions")
    names = sorted(d for d in os.listdir(sample) if os.path.isdir(os.path.join(sample, d)))
    if students <= len(names):
        return sample
    for s in range(students):
        src = os.path.join(sample, names[s % len(names)])
        dst = os.path.join(out, "student%05d" % s)
        os.makedirs(dst)
        for f in os.listdir(src):
            data = open(os.path.join(src, f), "rb").read()
            if f.endswith(".png"):
                data = grade_class.nudged(grade_class.read_png(data), s)
            open(os.path.join(dst, f), "wb").write(data)
    return out


def metric(text, series):
    m = re.search("^" + re.escape(series) + r" (\S+)$", text, re.M)
    return float(m.group(1)) if m else 0.0


def run(shadelab, submissions, cache, tmp):
    args = [shadelab, "serve", "--port", "0", "--no-access-log"]
    if not cache:
        args += ["--cache-bytes", "0"]
    server = subprocess.Popen(args, stdout=subprocess.PIPE, text=True)
    try:
        port = json.loads(server.stdout.readline())["port"]
        url = "http://127.0.0.1:%d" % port
        out = os.path.join(tmp, "out-%s" % ("cache" if cache else "nocache"))
        t = time.monotonic()
        subprocess.run([sys.executable, os.path.join(ROOT, "examples", "grade.py"), "--url", url,
                        "--assignment", os.path.join(ROOT, "examples", "assignment.json"),
                        "--submissions", submissions, "--out", out],
                       check=True, stdout=subprocess.DEVNULL)
        seconds = time.monotonic() - t
        text = urllib.request.urlopen(url + "/metrics").read().decode()
        summary = open(os.path.join(out, "summary.csv")).read()
        return seconds, text, summary
    finally:
        server.terminate()
        server.wait()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--shadelab", required=True)
    ap.add_argument("--students", type=int, default=2)
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="shadelab-class-")
    try:
        submissions = make_class(args.students, os.path.join(tmp, "class"))
        results = {}
        for cache in (False, True):
            seconds, text, summary = run(args.shadelab, submissions, cache, tmp)
            hit_l = metric(text, 'shadelab_cache_requests_total{result="hit",tier="local"}')
            miss = metric(text, 'shadelab_cache_requests_total{result="miss",tier="none"}')
            renders = metric(text, 'shadelab_runs_total{kind="render"}')
            fills = metric(text, 'shadelab_runs_total{kind="fill"}')
            compares = metric(text, 'shadelab_runs_total{kind="compare"}')
            results[cache] = summary
            rate = hit_l / (hit_l + miss) if hit_l + miss else 0.0
            print("students %d, cache %s: %.2f s; compares %d; lookups: %d hits, %d misses "
                  "(hit rate %.1f %%); renders and fills run outside compares: %d"
                  % (args.students, "on " if cache else "off", seconds, compares, hit_l, miss,
                     100 * rate, renders + fills), flush=True)
        same = results[False] == results[True]
        print("grades identical with and without the cache:", same)
        return 0 if same else 1
    finally:
        shutil.rmtree(tmp)


if __name__ == "__main__":
    sys.exit(main())
