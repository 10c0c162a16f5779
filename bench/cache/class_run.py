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
import struct
import subprocess
import sys
import tempfile
import time
import urllib.request
import zlib

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")


def chunks(data):
    pos = 8
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        yield kind, data[pos + 8:pos + 8 + length]
        pos += 12 + length


def chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))


def nudge_png(data, n):
    """The PNG with pixel n (mod its count) changed by 1 in its red channel; 8-bit RGB only."""
    ihdr = next(b for k, b in chunks(data) if k == b"IHDR")
    width, height, depth, color = struct.unpack(">IIBB", ihdr[:10])
    assert (depth, color) == (8, 2), "8-bit RGB PNGs only"
    raw = bytearray(zlib.decompress(b"".join(b for k, b in chunks(data) if k == b"IDAT")))
    stride = 1 + 3 * width
    # Undo the row filters (None, Sub, Up, Average, Paeth), so the pixel can be changed.
    prev = bytearray(3 * width)
    rows = []
    for y in range(height):
        f, row = raw[y * stride], bytearray(raw[y * stride + 1:(y + 1) * stride])
        for i in range(len(row)):
            a = row[i - 3] if i >= 3 else 0
            b = prev[i]
            c = prev[i - 3] if i >= 3 else 0
            if f == 1:
                row[i] = (row[i] + a) & 255
            elif f == 2:
                row[i] = (row[i] + b) & 255
            elif f == 3:
                row[i] = (row[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                row[i] = (row[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(row)
        prev = row
    p = n % (width * height)
    y, x = divmod(p, width)
    v = rows[y][3 * x]
    rows[y][3 * x] = v + 1 if v < 255 else v - 1
    out = b"".join(b"\x00" + bytes(r) for r in rows)
    return (data[:8] + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(out, 6)) +
            chunk(b"IEND", b""))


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
                data = nudge_png(data, s)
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
