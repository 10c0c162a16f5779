#!/usr/bin/env python3
"""End to end: start the real service (`shadelab serve --port 0`), grade the sample assignment
(examples/assignment.json, examples/submissions/) with examples/grade.py, and check the grades
a course would hand out.

    python3 grade_server_test.py --shadelab build/ci/server/shadelab --source .

The expected grades are the teacher's, not the service's: the `perfect` student answered every
problem right and rendered what was asked (full marks); `typical_mistakes` turned the rotation of
1.1 the wrong way, wrote 1.2's matrix for row vectors (transposed) and shaded the sphere with
Gouraud where Phong was asked: 6 of 10 points lost, each with its diagnosis. A third student,
made here, submits broken work (an unreadable entry, a missing answer, an image of the wrong
size, a file that is not a PNG) and must get zero for exactly those parts, with the reason.
"""

import argparse
import json
import os
import queue
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time
import unittest
import urllib.request
import zlib

ARGS = None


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


class GradeSample(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = Server(ARGS.shadelab)
        cls.tmp = tempfile.mkdtemp(prefix="shadelab-grade-")
        examples = os.path.join(ARGS.source, "examples")
        cls.grade_py = os.path.join(examples, "grade.py")
        cls.assignment_path = os.path.join(examples, "assignment.json")
        with open(cls.assignment_path, encoding="utf-8") as f:
            cls.assignment = json.load(f)

        # The shipped sample, plus a student whose work is broken in every way it can be.
        subs = os.path.join(cls.tmp, "submissions")
        shutil.copytree(os.path.join(examples, "submissions"), subs)
        careless = os.path.join(subs, "careless")
        os.makedirs(careless)
        with open(os.path.join(examples, "submissions", "perfect", "answers.json")) as f:
            answers = json.load(f)
        answers["1.1"]["matrix"][1][2] = "-sqr(3)/2"  # a typo the parser must name
        del answers["1.3"]
        with open(os.path.join(careless, "answers.json"), "w") as f:
            json.dump(answers, f)
        with open(os.path.join(careless, "phong_sphere.png"), "wb") as f:
            f.write(tiny_png(64, 64))
        with open(os.path.join(careless, "seed_fill.png"), "wb") as f:
            f.write(b"this is a JPEG, honest")

        cls.out = os.path.join(cls.tmp, "out")
        cls.grading = subprocess.run(
            [sys.executable, cls.grade_py, "--url", cls.server.url, "--assignment",
             cls.assignment_path, "--submissions", subs, "--out", cls.out],
            capture_output=True, text=True, timeout=300)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def results(self, student):
        with open(os.path.join(self.out, student, "results.json"), encoding="utf-8") as f:
            return json.load(f)

    def scores_by_id(self, student):
        return {t["name"].split(":")[0]: t for t in self.results(student)["tests"]}

    def test_grading_succeeded(self):
        self.assertEqual(self.grading.returncode, 0, self.grading.stderr)
        self.assertIn("perfect", self.grading.stdout)  # the summary table
        with open(os.path.join(self.out, "summary.csv"), encoding="utf-8") as f:
            rows = f.read().splitlines()
        self.assertEqual(len(rows), 4)  # header + three students
        self.assertTrue(rows[0].startswith("student,Problem 1.1"))

    def test_perfect_student_gets_full_marks(self):
        results = self.results("perfect")
        self.assertEqual(results["score"], 10)
        for t in results["tests"]:
            self.assertEqual(t["score"], t["max_score"], t["output"])
            self.assertEqual(t["status"], "passed")
        self.assertEqual(len(results["tests"]), 5)

    def test_typical_mistakes_lose_exactly_their_points(self):
        results = self.results("typical_mistakes")
        self.assertEqual(results["score"], 4)
        tests = self.scores_by_id("typical_mistakes")
        lost = {k for k, t in tests.items() if t["score"] < t["max_score"]}
        self.assertEqual(lost, {"Problem 1.1", "Problem 1.2", "Image phong_sphere"})
        self.assertEqual(tests["Problem 1.3"]["score"], 2)
        self.assertEqual(tests["Image seed_fill"]["score"], 2)

        # 1.1: the rotation by -60 degrees (matrix and point): the angle's sign.
        out11 = tests["Problem 1.1"]["output"]
        self.assertIn("wrong way", out11)
        self.assertNotIn("transpose", out11)
        self.assertIn("row 2, column 3 of the matrix: expected -0.866, you wrote 0.866", out11)
        # 1.2: written for row vectors: transposed, with the point right.
        out12 = tests["Problem 1.2"]["output"]
        self.assertIn("transpose", out12)
        self.assertNotIn("wrong way", out12)
        self.assertIn("row 4, column 2 of the matrix: expected 0, you wrote 6.83", out12)
        self.assertNotIn("of the point", out12)
        # The sphere: Gouraud where Phong was asked.
        outs = tests["Image phong_sphere"]["output"]
        self.assertIn("matches Gouraud shading", outs)
        self.assertNotIn("flat shading", outs)
        self.assertTrue(os.path.exists(os.path.join(self.out, "typical_mistakes",
                                                    "phong_sphere_diff.png")))

    def test_broken_work_gets_zero_with_the_reason(self):
        tests = self.scores_by_id("careless")
        self.assertEqual(tests["Problem 1.1"]["score"], 0)
        self.assertIn("could not be read", tests["Problem 1.1"]["output"])
        self.assertIn('row 2, column 3 of the matrix (you wrote "-sqr(3)/2")',
                      tests["Problem 1.1"]["output"])
        self.assertEqual(tests["Problem 1.2"]["score"], 2)
        self.assertEqual(tests["Problem 1.3"]["score"], 0)
        self.assertIn("No answer to problem 1.3", tests["Problem 1.3"]["output"])
        self.assertEqual(tests["Image phong_sphere"]["score"], 0)
        self.assertIn("64x64", tests["Image phong_sphere"]["output"])
        self.assertIn("128x128", tests["Image phong_sphere"]["output"])
        self.assertEqual(tests["Image seed_fill"]["score"], 0)
        self.assertIn("not a PNG", tests["Image seed_fill"]["output"])
        self.assertEqual(self.results("careless")["score"], 2)

    def test_assignment_problems_are_the_lectures_variant_1(self):
        with urllib.request.urlopen(self.server.url + "/v1/problems/rotation?variant=1",
                                    timeout=30) as response:
            served = json.load(response)
        self.assertEqual([p["id"] for p in served["problems"]],
                         [p["id"] for p in self.assignment["problems"]])
        for mine, theirs in zip(self.assignment["problems"], served["problems"]):
            self.assertEqual(mine["request"], theirs["request"], mine["id"])

    def test_server_logged_every_grading_request(self):
        # One JSON access-log line per request after "listening". grade.py made exactly 7
        # compares (2 per student, plus the Gouraud guess for typical_mistakes; careless's two
        # were 422s) and 8 checks (careless left 1.3 out; its 1.1 was a 422).
        def counts():
            records = [json.loads(line) for line in list(self.server.log)[1:] if line.strip()]
            out = {}
            for r in records:
                key = (r.get("path"), r.get("status"))
                out[key] = out.get(key, 0) + 1
            return out
        expected = {("/v1/compare", 200): 5, ("/v1/compare", 422): 2,
                    ("/v1/check", 200): 7, ("/v1/check", 422): 1}
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:  # the last lines may still be on their way
            if all(counts().get(k, 0) >= v for k, v in expected.items()):
                break
            time.sleep(0.1)
        got = counts()
        for key, value in expected.items():
            self.assertEqual(got.get(key, 0), value, f"{key}: {got}")


def main():
    global ARGS
    parser = argparse.ArgumentParser()
    parser.add_argument("--shadelab", required=True, help="the shadelab executable")
    parser.add_argument("--source", required=True, help="the repository root")
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)


if __name__ == "__main__":
    main()
