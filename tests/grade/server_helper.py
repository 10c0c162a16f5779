"""Shared by the grading tests that run against the real service: `shadelab serve --port 0`
on loopback (the port read from its first stdout line), and a PNG written with zlib alone."""

import json
import queue
import signal
import struct
import subprocess
import threading
import zlib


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

    def __init__(self, binary):
        self.process = subprocess.Popen(
            [binary, "serve", "--port", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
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


def missing_service_features(url):
    """What the grading client needs from the API that this service's OpenAPI document does not
    describe yet (lang and credit on POST /v1/check, kinds and angles on GET
    /v1/problems/rotation), as a list of names; empty when all are there."""
    import urllib.request
    with urllib.request.urlopen(url + "/openapi.json", timeout=30) as response:
        document = json.load(response)
    check = document["components"]["schemas"]["CheckRequest"]["properties"]
    rotation = [p["name"] for p in document["paths"]["/v1/problems/rotation"]["get"]
                .get("parameters", [])]
    wanted = {"POST /v1/check lang": "lang" in check, "POST /v1/check credit": "credit" in check,
              "GET /v1/problems/rotation kinds": "kinds" in rotation,
              "GET /v1/problems/rotation angles": "angles" in rotation}
    return [name for name, present in wanted.items() if not present]
