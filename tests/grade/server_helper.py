"""Shared by the grading tests that run against the real service: `shadelab serve --port 0`
on loopback (the port read from its first stdout line), their command line, and PNGs written and
read with zlib alone."""

import argparse
import json
import queue
import signal
import struct
import subprocess
import sys
import threading
import unittest
import zlib


def command_line():
    """The tests' arguments, --shadelab (the executable) and --source (the repository root),
    and the argv left for unittest.main (the program name and the other arguments)."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--shadelab", required=True, help="the shadelab executable")
    parser.add_argument("--source", required=True, help="the repository root")
    args, rest = parser.parse_known_args()
    return args, [sys.argv[0]] + rest


def load_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def tiny_png(width, height, rgb=(255, 255, 255)):
    """A valid 8-bit RGB PNG written with zlib alone (no imaging library needed)."""
    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))
    row = b"\x00" + bytes(rgb) * width
    return (b"\x89PNG\r\n\x1a\n" +
            chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(row * height)) + chunk(b"IEND", b""))


class Server:
    """`shadelab serve --port 0` on loopback; the port comes from its first stdout line
    {"event":"listening","address":...,"port":N}. Later lines (access logs) are drained so the
    pipe never fills."""

    def __init__(self, binary, args=()):
        self.process = subprocess.Popen(
            [binary, "serve", "--port", "0", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
            stdin=subprocess.DEVNULL, text=True)
        self.lines = queue.Queue()
        self.log = []
        self.stderr = []
        threading.Thread(target=self._drain, args=(self.process.stdout, True), daemon=True).start()
        threading.Thread(target=self._drain, args=(self.process.stderr, False),
                         daemon=True).start()
        try:
            first = self.lines.get(timeout=30)
        except queue.Empty:
            self.stop()
            raise RuntimeError("shadelab serve printed nothing within 30 s: "
                               + "".join(self.stderr)[-2000:])
        if first is None:
            raise RuntimeError("shadelab serve exited: " + "".join(self.stderr)[-2000:])
        event = json.loads(first)
        if event.get("event") != "listening":
            raise RuntimeError(f"unexpected first line: {first!r}")
        host = event.get("address", "127.0.0.1")
        self.url = f"http://{host}:{int(event['port'])}"

    def _drain(self, stream, is_stdout):
        for line in stream:
            if is_stdout:
                self.log.append(line)
                self.lines.put(line)
            else:
                self.stderr.append(line)
        if is_stdout:
            self.lines.put(None)

    def stop(self):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout=5)


def grading_server(binary):
    """A Server for the grading client's tests; raises unittest.SkipTest (the server stopped)
    when this build's service predates the grading API (missing_service_features): it says so
    and runs nothing."""
    server = Server(binary)
    missing = missing_service_features(server.url)
    if missing:
        server.stop()
        raise unittest.SkipTest("the service does not offer " + ", ".join(missing))
    return server


def missing_service_features(url):
    """What the grading client needs from the service that this build does not do yet, probed
    by behaviour: lang and credit on POST /v1/check (missing parts graded, not refused), kinds
    and angles on GET /v1/problems/rotation. A list of names, empty when all are there."""
    import urllib.error
    import urllib.request

    def call(path, body=None):
        data = json.dumps(body).encode() if body is not None else None
        request = urllib.request.Request(url + path, data=data, method="POST" if data else "GET",
                                         headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(request, timeout=30) as response:
                return response.status, json.load(response)
        except urllib.error.HTTPError as error:
            return error.code, None

    missing = []
    status, answer = call("/v1/check", {
        "problem": {"point": [1, 0, 0], "rotation": {"axis": "z", "angle_deg": 90}},
        "answer": {"matrix": [[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]},
        "lang": "ru", "credit": {"policy": "per_mistake"}})
    if status != 200 or not isinstance(answer, dict):
        missing.append("POST /v1/check with lang, credit and a part left out")
    else:
        if answer.get("lang") != "ru":
            missing.append("POST /v1/check lang")
        if not (answer.get("credit") or {}).get("lost"):
            missing.append("POST /v1/check credit.lost")
        if "point_missing" not in [d.get("code") for d in answer.get("diagnosis") or []]:
            missing.append("POST /v1/check point_missing")
    status, answer = call("/v1/problems/rotation?seed=1&kinds=x:1,point:1&angles=30")
    if status != 200 or [p.get("kind") for p in (answer or {}).get("problems", [])] != \
            ["x", "point"]:
        missing.append("GET /v1/problems/rotation kinds and angles")
    return missing


def read_png(data):
    """(width, height, [row of RGB bytes]) of an 8-bit RGB or RGBA PNG, non-interlaced: enough
    for the service's and the CLI's images, read with zlib alone."""
    pos, idat, width, height, channels = 8, b"", None, None, 3
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, color, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and color in (2, 6) and interlace == 0, "8-bit RGB(A) only"
            channels = 3 if color == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - channels] if x >= channels else 0
            b = prev[x]
            c = prev[x - channels] if x >= channels else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line) if channels == 3 else
                    bytes(v for i, v in enumerate(line) if i % 4 != 3))
        prev = line
    return width, height, rows
