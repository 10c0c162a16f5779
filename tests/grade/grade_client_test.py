#!/usr/bin/env python3
"""Tests of examples/grade.py's HTTP client and report wording against a stub service (Python's
http.server on 127.0.0.1): bounded retries of 503 + Retry-After, clear errors when the service
cannot be reached, and the explanations a student reads. The real service is exercised by
grade_server_test.py."""

import base64
import contextlib
import http.server
import io
import json
import os
import socket
import sys
import tempfile
import threading
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "examples"))
import grade  # noqa: E402


class Stub:
    """A loopback HTTP service answering from `routes`: path -> list of (status, headers, body)
    consumed in order (the last one repeats). Records every request."""

    def __init__(self, routes):
        self.routes = {k: list(v) for k, v in routes.items()}
        self.seen = []
        stub = self

        class Handler(http.server.BaseHTTPRequestHandler):
            def log_message(self, *args):
                pass

            def _answer(self):
                length = int(self.headers.get("Content-Length") or 0)
                body = json.loads(self.rfile.read(length)) if length else None
                stub.seen.append((self.command, self.path, body))
                queue = stub.routes.get(self.path.split("?")[0])
                if not queue:
                    status, headers, payload = 404, {}, {"title": "Not Found"}
                else:
                    status, headers, payload = queue[0] if len(queue) == 1 else queue.pop(0)
                    if callable(payload):
                        payload = payload(body)
                data = json.dumps(payload).encode()
                self.send_response(status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                for k, v in headers.items():
                    self.send_header(k, v)
                self.end_headers()
                self.wfile.write(data)

            do_GET = _answer
            do_POST = _answer

        self.server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.server.server_address[1]}"
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.server.shutdown()
        self.server.server_close()


def free_port():
    """A loopback port nobody listens on (bound, then released)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


OK_CHECK = {"correct": True, "score": 1, "expected": {}, "max_abs_error": 0,
            "entries_wrong": [], "diagnosis": []}


class RetryTest(unittest.TestCase):
    def test_503_with_retry_after_is_retried_then_succeeds(self):
        busy = (503, {"Retry-After": "0"}, {"title": "Service Unavailable"})
        with Stub({"/v1/check": [busy, busy, (200, {}, OK_CHECK)]}) as stub:
            client = grade.Client(stub.url, retries=3, log=lambda m: None)
            status, body = client.call("POST", "/v1/check", {"x": 1})
            self.assertEqual(status, 200)
            self.assertTrue(body["correct"])
            self.assertEqual(len(stub.seen), 3)

    def test_retries_are_bounded(self):
        busy = (503, {"Retry-After": "0"}, {"title": "Service Unavailable"})
        with Stub({"/v1/check": [busy]}) as stub:
            client = grade.Client(stub.url, retries=2, log=lambda m: None)
            with self.assertRaises(grade.ServiceError) as ctx:
                client.call("POST", "/v1/check", {})
            self.assertIn("overloaded", str(ctx.exception))
            self.assertEqual(len(stub.seen), 3)  # the first try and two retries

    def test_retry_after_is_honoured_and_capped(self):
        self.assertEqual(grade.retry_after_seconds("3", 1, 30), 3)
        self.assertEqual(grade.retry_after_seconds("3600", 1, 30), 30)
        self.assertEqual(grade.retry_after_seconds(None, 4, 30), 4)
        self.assertEqual(grade.retry_after_seconds("soon", 4, 30), 4)
        future = time.strftime("%a, %d %b %Y %H:%M:%S GMT", time.gmtime(time.time() + 10))
        self.assertTrue(5 <= grade.retry_after_seconds(future, 1, 30) <= 10)
        past = "Wed, 21 Oct 2015 07:28:00 GMT"
        self.assertEqual(grade.retry_after_seconds(past, 1, 30), 0)

    def test_waits_as_told(self):
        busy = (429, {"Retry-After": "1"}, {"title": "Too Many Requests"})
        with Stub({"/v1/check": [busy, (200, {}, OK_CHECK)]}) as stub:
            client = grade.Client(stub.url, retries=1, log=lambda m: None)
            started = time.monotonic()
            self.assertEqual(client.call("POST", "/v1/check", {})[0], 200)
            self.assertGreaterEqual(time.monotonic() - started, 0.9)


class ConnectionTest(unittest.TestCase):
    def test_unreachable_service_is_a_clear_error(self):
        client = grade.Client(f"http://127.0.0.1:{free_port()}", log=lambda m: None)
        with self.assertRaises(grade.ServiceError) as ctx:
            client.call("GET", "/healthz")
        self.assertIn("cannot reach the shadelab service", str(ctx.exception))
        self.assertIn("connection refused", str(ctx.exception))

    def test_main_exits_2_and_writes_no_results(self):
        with tempfile.TemporaryDirectory() as tmp:
            sub = os.path.join(tmp, "subs", "alice")
            os.makedirs(sub)
            with open(os.path.join(sub, "answers.json"), "w") as f:
                json.dump({"1.1": {"point": [1, 2, 3]}}, f)
            assignment = os.path.join(tmp, "a.json")
            with open(assignment, "w") as f:
                json.dump({"problems": [{"id": "1.1", "points": 1, "request": {}}]}, f)
            err = io.StringIO()
            with contextlib.redirect_stderr(err):
                code = grade.main(["--url", f"http://127.0.0.1:{free_port()}", "--assignment",
                                   assignment, "--submissions", os.path.join(tmp, "subs"),
                                   "--out", os.path.join(tmp, "out")])
            self.assertEqual(code, 2)
            self.assertIn("cannot reach", err.getvalue())
            self.assertFalse(os.path.exists(os.path.join(tmp, "out", "alice", "results.json")))


class ReportTest(unittest.TestCase):
    """What a student reads, from canned service answers."""

    def grade_one(self, routes, answers, scenes=(), files=None):
        with tempfile.TemporaryDirectory() as tmp, Stub(routes) as stub:
            sub = os.path.join(tmp, "subs", "bob")
            os.makedirs(sub)
            if answers is not None:
                with open(os.path.join(sub, "answers.json"), "w") as f:
                    f.write(answers if isinstance(answers, str) else json.dumps(answers))
            for name, data in (files or {}).items():
                with open(os.path.join(sub, name), "wb") as f:
                    f.write(data)
            assignment = {"tolerance": 0.001,
                          "problems": [{"id": "1.1", "name": "R_x(60)", "points": 2,
                                        "request": {"point": [10, 0, 10]}}],
                          "scenes": list(scenes)}
            path = os.path.join(tmp, "a.json")
            with open(path, "w") as f:
                json.dump(assignment, f)
            out = os.path.join(tmp, "out")
            with contextlib.redirect_stdout(io.StringIO()):
                code = grade.main(["--url", stub.url, "--assignment", path, "--submissions",
                                   os.path.join(tmp, "subs"), "--out", out])
            self.assertEqual(code, 0)
            with open(os.path.join(out, "bob", "results.json")) as f:
                results = json.load(f)
            return results, stub.seen, os.listdir(os.path.join(out, "bob"))

    def test_transposed_answer_is_explained(self):
        answer = {"correct": False, "score": 0.8, "max_abs_error": 1.7,
                  "entries_wrong": [{"pointer": "/answer/matrix/1/2", "expected": -0.8660254,
                                     "got": 0.8660254}],
                  "diagnosis": [{"code": "transposed", "message": "row convention"}]}
        results, seen, _ = self.grade_one({"/v1/check": [(200, {}, answer)]},
                                          {"1.1": {"matrix": [[1]], "point": [1, 2, 3],
                                                   "note": "ignored"}})
        self.assertEqual(seen[0][2]["answer"], {"matrix": [[1]], "point": [1, 2, 3]})
        self.assertEqual(seen[0][2]["tolerance"], 0.001)
        test = results["tests"][0]
        self.assertEqual((test["score"], test["max_score"], test["status"]), (0, 2, "failed"))
        self.assertIn("transpose", test["output"])
        self.assertIn("row 2, column 3 of the matrix: expected -0.866, you wrote 0.866",
                      test["output"])
        self.assertEqual(results["score"], 0)

    def test_unreadable_entry_is_the_students_fault(self):
        problem = {"status": 422, "title": "Unprocessable", "detail": "x",
                   "errors": [{"pointer": "/answer/matrix/0/0", "message": "cannot parse 'sqr(3)'"}]}
        results, _, _ = self.grade_one({"/v1/check": [(422, {}, problem)]},
                                       {"1.1": {"matrix": [["sqr(3)"]]}})
        test = results["tests"][0]
        self.assertEqual(test["score"], 0)
        self.assertIn("could not be read", test["output"])
        self.assertIn('row 1, column 1 of the matrix (you wrote "sqr(3)"): cannot parse',
                      test["output"])

    def test_missing_and_broken_answers(self):
        results, seen, _ = self.grade_one({"/v1/check": [(200, {}, OK_CHECK)]}, None)
        self.assertIn("No answers.json", results["tests"][0]["output"])
        self.assertEqual(seen, [])
        results, _, _ = self.grade_one({"/v1/check": [(200, {}, OK_CHECK)]}, "{not json")
        self.assertIn("not valid JSON", results["tests"][0]["output"])
        results, _, _ = self.grade_one({"/v1/check": [(200, {}, OK_CHECK)]}, {"1.2": {}})
        self.assertIn("No answer to problem 1.1", results["tests"][0]["output"])

    def test_failed_image_tries_the_listed_mistakes(self):
        scene = {"id": "sphere", "name": "Phong sphere", "file": "sphere.png", "points": 3,
                 "kind": "render", "request": {"shading": "phong", "width": 8},
                 "aliasing_tolerance": True,
                 "mistakes": [{"code": "flat", "request_patch": {"shading": "flat"},
                               "message": "You used flat shading."},
                              {"code": "gouraud", "request_patch": {"shading": "gouraud"},
                               "message": "You used Gouraud shading."}]}
        diff = base64.b64encode(b"\x89PNG fake").decode()

        def compare(body):
            shading = body["request"]["shading"]
            return {"pass": shading == "gouraud", "max_error": 0.4, "percent_failed": 7.5,
                    "max_error_pixel": [3, 4], "threshold": 0.02, "fail_percent": 0.5,
                    "diff_png_base64": diff}

        results, seen, files = self.grade_one(
            {"/v1/check": [(200, {}, OK_CHECK)], "/v1/compare": [(200, {}, compare)]},
            {"1.1": {"point": [1, 2, 3]}}, scenes=[scene], files={"sphere.png": b"PNGDATA"})
        bodies = [b for m, p, b in seen if p == "/v1/compare"]
        self.assertEqual([b["request"]["shading"] for b in bodies], ["phong", "flat", "gouraud"])
        self.assertEqual(bodies[0]["candidate_png_base64"], base64.b64encode(b"PNGDATA").decode())
        self.assertTrue(all(b["aliasing_tolerance"] is True for b in bodies))
        self.assertEqual(bodies[1]["request"]["width"], 8)  # merge patch keeps the rest
        test = results["tests"][1]
        self.assertEqual((test["score"], test["max_score"]), (0, 3))
        self.assertIn("7.5% of the pixels", test["output"])
        self.assertIn("pixel (3, 4)", test["output"])
        self.assertIn("You used Gouraud shading.", test["output"])
        self.assertNotIn("flat shading", test["output"])
        self.assertIn("sphere_diff.png", files)
        self.assertEqual(results["score"], 2)

    def test_missing_image(self):
        scene = {"id": "fill", "file": "fill.png", "points": 1, "kind": "fill", "request": {}}
        results, seen, _ = self.grade_one({"/v1/check": [(200, {}, OK_CHECK)]},
                                          {"1.1": {"point": [1, 2, 3]}}, scenes=[scene])
        self.assertIn("No image fill.png was submitted", results["tests"][1]["output"])
        self.assertFalse(any(p == "/v1/compare" for _, p, _ in seen))


class HelpersTest(unittest.TestCase):
    def test_merge_patch_follows_rfc7386(self):
        self.assertEqual(grade.merge_patch({"a": 1, "b": {"c": 2, "d": 3}},
                                           {"b": {"c": None, "e": 4}, "f": [1]}),
                         {"a": 1, "b": {"d": 3, "e": 4}, "f": [1]})

    def test_pointers_in_students_words(self):
        self.assertEqual(grade.describe_pointer("/answer/matrix/0/3"),
                         "row 1, column 4 of the matrix")
        self.assertEqual(grade.describe_pointer("/answer/point/2"), "coordinate z of the point")


if __name__ == "__main__":
    unittest.main(verbosity=2)
