#!/usr/bin/env python3
"""Unit tests of the grading client (examples/grade.py and examples/grading/) against a stub
service (Python's http.server on 127.0.0.1): the assignment's JSON Schema and the stdlib
validator held to python3-jsonschema, exit statuses, bounded retries, the seed derivation, the
handling of broken answers, and the platforms' result formats checked against JSON Schemas
written from their documentation. The real service is exercised by grade_server_test.py."""

import contextlib
import copy
import hashlib
import http.server
import io
import json
import os
import random
import socket
import sys
import tempfile
import threading
import unittest

import jsonschema

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLES = os.path.join(HERE, "..", "..", "examples")
sys.path.insert(0, EXAMPLES)
import grade  # noqa: E402
from grading import core, formats, schema  # noqa: E402
from grading.service import Client, ServiceError, retry_after_seconds  # noqa: E402


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


ASSIGNMENT_SCHEMA = load(core.SCHEMA_PATH)
SAMPLE = load(os.path.join(EXAMPLES, "assignment.json"))
GRADESCOPE_SCHEMA = load(os.path.join(HERE, "schemas", "gradescope_results.schema.json"))
PRAIRIELEARN_SCHEMA = load(os.path.join(HERE, "schemas", "prairielearn_results.schema.json"))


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


@contextlib.contextmanager
def refused_port():
    """A loopback port that refuses every connection while the `with` lasts: a socket bound to
    it that never listens, without SO_REUSEADDR, so that no other socket can bind it meanwhile
    (a port bound and released at once could be a parallel test's server's by the time the
    client connects)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        yield s.getsockname()[1]


OK_CHECK = {"correct": True, "score": 1, "expected": {}, "max_abs_error": 0, "lang": "en",
            "entries_wrong": [], "diagnosis": [],
            "credit": {"policy": "per_entry", "entries_total": 15, "entries_right": 15,
                       "lost": []}}

VARIANTS = {
    "title": "Variants", "lang": "ru",
    "variants": {"salt": "2026-hw3", "id_prefix": "v",
                 "filters": {"counts": {"x": 1, "point": 1, "arbitrary": 1},
                             "angles_deg": [30, 60, 120]},
                 "points": 2, "credit": {"policy": "per_mistake",
                                         "deductions": {"transposed": 0.5}}},
    "scenes": copy.deepcopy(SAMPLE["scenes"]),
}


def full_errors(document, schema_document=ASSIGNMENT_SCHEMA):
    return list(jsonschema.Draft202012Validator(schema_document).iter_errors(document))


class SchemaTest(unittest.TestCase):
    def test_the_schema_is_a_valid_draft_2020_12_schema(self):
        jsonschema.Draft202012Validator.check_schema(ASSIGNMENT_SCHEMA)
        for path in (GRADESCOPE_SCHEMA, PRAIRIELEARN_SCHEMA):
            jsonschema.Draft202012Validator.check_schema(path)

    def test_shipped_assignments_are_valid(self):
        shipped = [SAMPLE, VARIANTS,
                   load(os.path.join(EXAMPLES, "prairielearn", "questions", "shadelabRotation",
                                     "tests", "assignment.json"))]
        for document in shipped:
            self.assertEqual(schema.validate(document, ASSIGNMENT_SCHEMA), [])
            self.assertEqual(full_errors(document), [])

    def test_field_and_reason(self):
        cases = [
            ({"title": "x", "problem_set": [1]},
             ("/problem_set", "must be an object, got an array ([1])")),
            ({"title": "x", "problems": [{"id": "1", "points": 2}]},
             ("/problems/0/request", "is required")),
            (dict(SAMPLE, partial_credit=True), ("/partial_credit", "is not a known key")),
            ({"title": "x"}, ("", "gives nothing to grade")),
            ({"title": "x", "problem_set": {"variant": 3}},
             ("/problem_set/variant", "must be one of 1, 2; got 3")),
            ({"title": "x", "problem_set": {"variant": 1, "seed": 4}},
             ("/problem_set", "must give either variant")),
            ({"title": "x", "variants": {"salt": "s", "filters": {"kinds": ["through"]}}},
             ("/variants/filters/kinds/0", "must be one of")),
            ({"title": "x", "problems": [{"id": "1", "request": {"point": [1, 2, 3]},
                                          "credit": {"policy": "per_entry",
                                                     "deductions": {"transposed": 0.5}}}]},
             ("/problems/0/credit", "deductions are given only with the per_mistake policy")),
            ({"title": "x", "problems": [{"id": "1", "request": {"a": 1}, "credit": {
                "policy": "per_mistake", "deductions": {"tranposed": 0.5}}}]},
             ("/problems/0/credit/deductions/tranposed", "the key must be one of")),
            ({"title": "x", "scenes": [dict(SAMPLE["scenes"][0], points=0)]},
             ("/scenes/0/points", "must be more than 0, got 0")),
        ]
        for document, (pointer, reason) in cases:
            errors = core.check_assignment(document)
            self.assertTrue(any(p == pointer and reason in r for p, r in errors),
                            f"{document}: {errors}")
            self.assertNotEqual(full_errors(document), [], document)

    def test_ids_must_be_unique(self):
        document = copy.deepcopy(SAMPLE)
        document["problems"][1]["id"] = "1.1"
        self.assertIn(("/problems/1/id", "repeats the id '1.1' of /problems/0/id"),
                      core.check_assignment(document))

    def test_mistake_codes_must_be_unique_in_a_scene(self):
        document = copy.deepcopy(SAMPLE)
        mistakes = document["scenes"][0]["mistakes"]
        mistakes[1]["code"] = mistakes[0]["code"]
        self.assertEqual(core.check_assignment(document),
                         [("/scenes/0/mistakes/1/code", "repeats the code of /scenes/0/mistakes/0")])
        # A Russian message alone is allowed: English feedback gets the service's default.
        document = copy.deepcopy(SAMPLE)
        del document["scenes"][0]["mistakes"][0]["message"]
        self.assertEqual(core.check_assignment(document), [])

    def test_agrees_with_python3_jsonschema_on_many_documents(self):
        rng = random.Random(12)
        replacements = [None, True, 0, -1, 1.5, 2, 1e300, "", "x", "x" * 300, [], [1], {},
                        {"zz": 1}, "per_mistake", "point", 60, 2 ** 64]
        seeds = [SAMPLE, VARIANTS, {"title": "t", "problem_set": {"seed": 5, "count": 3}}]
        agree = {True: 0, False: 0}
        for n in range(800):
            document = copy.deepcopy(rng.choice(seeds))
            for _ in range(rng.choice([0, 1, 1, 2, 3])):
                mutate(document, rng, replacements)
            mine = schema.validate(document, ASSIGNMENT_SCHEMA)
            theirs = full_errors(document)
            self.assertEqual(not mine, not theirs, f"#{n}: {json.dumps(document)[:400]}\n"
                             f"mine: {mine[:3]}\ntheirs: {[e.message for e in theirs[:3]]}")
            agree[not mine] += 1
        # Both verdicts occur often: the comparison is not vacuous.
        self.assertGreater(agree[True], 80)
        self.assertGreater(agree[False], 80)

    def test_grade_py_refuses_before_any_request(self):
        with Stub({}) as stub, tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "a.json")
            for document in ({"title": "x", "problem_set": [1]},
                             {"title": "x", "problems": [{"id": "1"}]}, "not json"):
                with open(path, "w") as f:
                    f.write(document if isinstance(document, str) else json.dumps(document))
                err = io.StringIO()
                with contextlib.redirect_stderr(err):
                    code = grade.main(["--url", stub.url, "--assignment", path,
                                       "--submissions", tmp, "--out", tmp])
                self.assertEqual(code, grade.EXIT_ASSIGNMENT, err.getvalue())
                self.assertNotIn("Traceback", err.getvalue())
                self.assertIn("is not valid", err.getvalue())
                if document == "not json":
                    self.assertIn("(the whole file): is not valid JSON", err.getvalue())
                elif "problems" in document:
                    self.assertIn("/problems/0/request: is required", err.getvalue())
            self.assertEqual(stub.seen, [])


def mutate(document, rng, replacements):
    """One random edit somewhere in the document: a key removed or added, a value replaced."""
    containers = []

    def walk(node, depth):
        if isinstance(node, (dict, list)) and node:
            containers.append(node)
            for child in (node.values() if isinstance(node, dict) else node):
                if depth < 6:
                    walk(child, depth + 1)
    walk(document, 0)
    if not containers:
        return
    node = rng.choice(containers)
    if isinstance(node, dict):
        key = rng.choice(list(node))
        action = rng.random()
        if action < 0.25:
            del node[key]
        elif action < 0.4:
            node[rng.choice(["zz", "Points", "partial_credit", "seed", "kinds"])] = \
                rng.choice(replacements)
        else:
            node[key] = copy.deepcopy(rng.choice(replacements))
    else:
        index = rng.randrange(len(node))
        if rng.random() < 0.3:
            node.append(copy.deepcopy(node[index]))
        else:
            node[index] = copy.deepcopy(rng.choice(replacements))


class ExitStatusTest(unittest.TestCase):
    def run_main(self, argv):
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = grade.main(argv)
        self.assertNotIn("Traceback", err.getvalue())
        return code, err.getvalue()

    def test_usage_errors_exit_1(self):
        code, err = self.run_main(["--assignment", "a.json", "--bogus"])
        self.assertEqual(code, grade.EXIT_USAGE)
        self.assertIn("unrecognized arguments: --bogus", err)
        with tempfile.TemporaryDirectory() as tmp:
            sample = os.path.join(EXAMPLES, "assignment.json")
            code, err = self.run_main(["--url", "http://127.0.0.1:1", "--assignment", sample,
                                       "--submissions", os.path.join(tmp, "none"), "--out", tmp])
            self.assertEqual(code, grade.EXIT_USAGE)
            self.assertIn("is not a folder", err)

    def test_unreachable_service_exits_2_and_writes_no_results(self):
        with tempfile.TemporaryDirectory() as tmp:
            os.makedirs(os.path.join(tmp, "subs", "alice"))
            with open(os.path.join(tmp, "subs", "alice", "answers.json"), "w") as f:
                json.dump({"1.1": {"matrix": [[1, 0, 0, 0]] * 4}}, f)
            with refused_port() as port:
                code, err = self.run_main(["--url", f"http://127.0.0.1:{port}", "--assignment",
                                           os.path.join(EXAMPLES, "assignment.json"),
                                           "--submissions", os.path.join(tmp, "subs"),
                                           "--out", os.path.join(tmp, "out")])
            self.assertEqual(code, grade.EXIT_SERVICE)
            self.assertIn("cannot reach the shadelab service", err)
            self.assertFalse(os.path.exists(os.path.join(tmp, "out", "alice", "results.json")))

    def test_check_only_validates(self):
        code, _ = self.run_main(["--assignment", os.path.join(EXAMPLES, "assignment.json"),
                                 "--check"])
        self.assertEqual(code, grade.EXIT_OK)


class RetryTest(unittest.TestCase):
    def client(self, url, retries):
        waits = []
        return Client(url, retries=retries, log=lambda m: None, sleep=waits.append), waits

    def test_503_with_retry_after_is_retried_then_succeeds(self):
        busy = (503, {"Retry-After": "7"}, {"title": "Service Unavailable"})
        with Stub({"/v1/check": [busy, busy, (200, {}, OK_CHECK)]}) as stub:
            client, waits = self.client(stub.url, 3)
            status, body = client.call("POST", "/v1/check", {"x": 1})
            self.assertEqual((status, body["correct"]), (200, True))
            self.assertEqual(len(stub.seen), 3)
            self.assertEqual(waits, [7, 7])  # as told by Retry-After

    def test_retries_are_bounded(self):
        busy = (429, {"Retry-After": "0"}, {"title": "Too Many Requests"})
        with Stub({"/v1/check": [busy]}) as stub:
            client, _ = self.client(stub.url, 2)
            with self.assertRaises(ServiceError) as ctx:
                client.call("POST", "/v1/check", {})
            self.assertIn("overloaded", str(ctx.exception))
            self.assertEqual(len(stub.seen), 3)  # the first try and two retries

    def test_retry_after_is_honoured_and_capped(self):
        self.assertEqual(retry_after_seconds("3", 1, 30), 3)
        self.assertEqual(retry_after_seconds("3600", 1, 30), 30)
        self.assertEqual(retry_after_seconds(None, 4, 30), 4)
        self.assertEqual(retry_after_seconds("soon", 4, 30), 4)
        self.assertEqual(retry_after_seconds("Wed, 21 Oct 2015 07:28:00 GMT", 1, 30), 0)

    def test_unreachable_service_is_a_clear_error(self):
        with refused_port() as port, self.assertRaises(ServiceError) as ctx:
            Client(f"http://127.0.0.1:{port}", log=lambda m: None).call("GET", "/healthz")
        self.assertIn("connection refused", str(ctx.exception))


class RawServer:
    """A loopback TCP server answering each request with the next of `answers` (raw bytes),
    closing the connection after an answer marked close=True."""

    def __init__(self, answers):
        self.answers = list(answers)
        self.connections = 0
        self.listener = socket.socket()
        self.listener.bind(("127.0.0.1", 0))
        self.listener.listen(4)
        self.url = f"http://127.0.0.1:{self.listener.getsockname()[1]}"
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self):
        while self.answers:
            conn, _ = self.listener.accept()
            self.connections += 1
            with conn:
                while self.answers:
                    data = b""
                    while b"\r\n\r\n" not in data:
                        chunk = conn.recv(65536)
                        if not chunk:
                            break
                        data += chunk
                    if not data:
                        break
                    head, _, body = data.partition(b"\r\n\r\n")
                    length = [int(line.split(b":")[1]) for line in head.split(b"\r\n")
                              if line.lower().startswith(b"content-length:")]
                    while length and len(body) < length[0]:
                        body += conn.recv(65536)
                    answer, close = self.answers.pop(0)
                    conn.sendall(answer)
                    if close:
                        break
        self.listener.close()


class PlainHttpTest(unittest.TestCase):
    def test_chunked_bodies_keep_alive_and_close(self):
        chunked = (b"HTTP/1.1 200 OK\r\nContent-Type: application/json\r\n"
                   b"Transfer-Encoding: chunked\r\n\r\n4\r\n{\"a\"\r\n3\r\n: 1\r\n1\r\n}\r\n0\r\n\r\n")
        sized = b"HTTP/1.1 200 OK\r\nContent-Length: 8\r\n\r\n{\"b\": 2}"
        closing = b"HTTP/1.1 200 OK\r\nConnection: close\r\nContent-Length: 8\r\n\r\n{\"c\": 3}"
        old = b"HTTP/1.0 200 OK\r\nContent-Length: 8\r\n\r\n{\"d\": 4}"
        server = RawServer([(chunked, False), (sized, False), (closing, True), (old, True),
                            (sized, True)])
        client = Client(server.url, log=lambda m: None)
        self.assertEqual(client.call("POST", "/v1/check", {"x": 1}), (200, {"a": 1}))
        self.assertEqual(client.call("GET", "/x"), (200, {"b": 2}))
        self.assertEqual(client.call("GET", "/x"), (200, {"c": 3}))
        self.assertEqual(client.call("GET", "/x"), (200, {"d": 4}))
        self.assertEqual(client.call("GET", "/x"), (200, {"b": 2}))
        self.assertEqual(server.connections, 3)  # kept alive until told otherwise

    def test_a_connection_the_server_dropped_is_opened_again(self):
        sized = b"HTTP/1.1 200 OK\r\nContent-Length: 8\r\n\r\n{\"b\": 2}"
        server = RawServer([(sized, True), (sized, True)])  # closes without saying so
        client = Client(server.url, log=lambda m: None, sleep=lambda s: None)
        self.assertEqual(client.call("GET", "/x"), (200, {"b": 2}))
        self.assertEqual(client.call("GET", "/x"), (200, {"b": 2}))
        self.assertEqual(server.connections, 2)


class PipelineServer:
    """A loopback server that reads requests from one buffer (so pipelined ones are seen
    together) and answers each with {"path": ..., "n": ...}; `plan` maps the n-th request
    (from 0, over all connections) to "503" or "drop" (close without answering)."""

    def __init__(self, plan=None):
        self.plan = plan or {}
        self.count = 0
        self.connections = 0
        self.buffered_at_first = []  # per connection: complete requests buffered at its first
        self.listener = socket.socket()
        self.listener.bind(("127.0.0.1", 0))
        self.listener.listen(4)
        self.url = f"http://127.0.0.1:{self.listener.getsockname()[1]}"
        threading.Thread(target=self._serve, daemon=True).start()

    @staticmethod
    def _split(data):
        """(complete requests as (path, body), the rest) of a buffer."""
        out = []
        while b"\r\n\r\n" in data:
            head, _, rest = data.partition(b"\r\n\r\n")
            length = [int(line.split(b":")[1]) for line in head.split(b"\r\n")
                      if line.lower().startswith(b"content-length:")]
            n = length[0] if length else 0
            if len(rest) < n:
                break
            out.append((head.split(b" ")[1].decode(), rest[:n]))
            data = rest[n:]
        return out, data

    def _serve(self):
        while True:
            try:
                conn, _ = self.listener.accept()
            except OSError:
                return
            self.connections += 1
            first = True
            with conn, contextlib.suppress(ConnectionResetError, BrokenPipeError):
                # The client may hang up before the batch's last answers are written (it closes
                # its connection at a 503 and asks again on a new one): that connection ends,
                # the next is served.
                data, alive = b"", True
                while alive:
                    chunk = conn.recv(1 << 20)
                    if not chunk:
                        break
                    requests, data = self._split(data + chunk)
                    if first and requests:
                        self.buffered_at_first.append(len(requests))
                        first = False
                    for path, _ in requests:
                        action = self.plan.get(self.count)
                        self.count += 1
                        if action == "drop":
                            alive = False
                            break
                        if action == "503":
                            body = b'{"title": "busy"}'
                            conn.sendall(b"HTTP/1.1 503 Service Unavailable\r\nRetry-After: 0\r\n"
                                         b"Content-Length: %d\r\n\r\n%s" % (len(body), body))
                            continue
                        body = json.dumps({"path": path, "n": self.count - 1}).encode()
                        conn.sendall(b"HTTP/1.1 200 OK\r\nContent-Length: %d\r\n\r\n%s"
                                     % (len(body), body))

    def close(self):
        self.listener.close()


class PipelineTest(unittest.TestCase):
    CALLS = [("POST", "/v1/check", {"i": 0}), ("POST", "/v1/check", {"i": 1}),
             ("POST", "/v1/compare", {"i": 2})]

    def client(self, url):
        return Client(url, log=lambda m: None, sleep=lambda s: None)

    def test_a_batch_goes_out_in_one_write_and_comes_back_in_order(self):
        server = PipelineServer()
        self.addCleanup(server.close)
        answers = self.client(server.url).call_many(self.CALLS)
        self.assertEqual(answers, [(200, {"path": "/v1/check", "n": 0}),
                                   (200, {"path": "/v1/check", "n": 1}),
                                   (200, {"path": "/v1/compare", "n": 2})])
        self.assertEqual(server.buffered_at_first, [3])  # all three before the first answer
        self.assertEqual(server.connections, 1)

    def test_answers_a_dropped_connection_did_not_give_are_asked_again(self):
        server = PipelineServer({1: "drop"})
        self.addCleanup(server.close)
        answers = self.client(server.url).call_many(self.CALLS)
        self.assertEqual([a[1]["path"] for a in answers], ["/v1/check", "/v1/check",
                                                            "/v1/compare"])
        self.assertEqual([a[1]["n"] for a in answers], [0, 2, 3])
        self.assertEqual(server.connections, 2)

    def test_a_503_in_a_batch_is_retried_on_its_own(self):
        server = PipelineServer({1: "503"})
        self.addCleanup(server.close)
        answers = self.client(server.url).call_many(self.CALLS)
        self.assertEqual([a[0] for a in answers], [200, 200, 200])
        self.assertEqual([a[1]["path"] for a in answers], ["/v1/check", "/v1/check",
                                                            "/v1/compare"])

    def test_variants_of_several_students_come_in_one_batch(self):
        batches = []

        class Problems:
            def call_many(self, requests):
                batches.append([r[1] for r in requests])
                return [(200, {"problems": [{"id": "r.1", "request": {"path": r[1]},
                                             "text_en": "t", "text_ru": "т"}]})
                        for r in requests]

        assignment = {"variants": {"salt": "s", "filters": {"kinds": ["x"]}, "points": 3}}
        out = core.students_problems(Problems(), assignment, [], ["alice", "bob"])
        seeds = [core.student_seed("s", n) for n in ("alice", "bob")]
        self.assertEqual(batches, [[f"/v1/problems/rotation?seed={seed}&kinds=x"
                                    for seed in seeds]])
        self.assertEqual([seed for _, seed in out], seeds)
        self.assertEqual([(p[0]["id"], p[0]["points"], p[0]["request"]["path"]) for p, _ in out],
                         [("v1", 3, batches[0][0]), ("v1", 3, batches[0][1])])

    def test_grading_a_student_batches_the_first_requests(self):
        seen = []

        class Recording:
            def call(self, *request):
                seen.append(("call", request[1]))
                return 200, {}

            def call_many(self, requests):
                seen.append(("batch", [r[1] for r in requests]))
                return [(200, {"round": 1})] * len(requests)

        def steps(k):
            first = yield ("POST", f"/first/{k}", None)
            if k == 1:
                yield ("POST", "/again/1", None)
            return (k, first)

        results = core.run_all_steps(Recording(), [steps(0), steps(1), steps(2)])
        self.assertEqual(results, [(k, (200, {"round": 1})) for k in range(3)])
        self.assertEqual(seen, [("batch", ["/first/0", "/first/1", "/first/2"]),
                                ("call", "/again/1")])


class SeedTest(unittest.TestCase):
    def test_documented_derivation(self):
        # The first 8 bytes, big-endian, of SHA-256("2026-hw3\nalice"), and a pinned value.
        digest = hashlib.sha256(b"2026-hw3\nalice").hexdigest()
        self.assertEqual(core.student_seed("2026-hw3", "alice"), int(digest[:16], 16))
        self.assertEqual(core.student_seed("2026-hw3", "alice"), PINNED_ALICE_SEED)
        self.assertNotEqual(core.student_seed("2026-hw3", "bob"),
                            core.student_seed("2026-hw4", "bob"))
        self.assertLess(core.student_seed("s", "Иванов И. И."), 2 ** 64)

    def test_filters_become_the_services_query(self):
        self.assertEqual(core.filters_query({"counts": {"x": 1, "point": 2},
                                             "angles_deg": [30, 60]}),
                         {"kinds": "x:1,point:2", "angles": "30,60"})
        self.assertEqual(core.filters_query({"kinds": ["x", "arbitrary"], "count": 4}),
                         {"kinds": "x,arbitrary", "count": 4})

    def test_each_student_asks_for_their_seed(self):
        problem = {"id": "r1.1", "kind": "x", "text_en": "e", "text_ru": "р",
                   "request": {"point": [1, 2, 3], "rotation": {"axis": "x", "angle_deg": 30}}}
        with Stub({"/v1/problems/rotation": [(200, {}, {"problems": [problem, problem]})]}) as stub:
            client = Client(stub.url, log=lambda m: None)
            problems, seed = core.student_problems(client, VARIANTS, [], "alice")
            self.assertEqual(seed, core.student_seed("2026-hw3", "alice"))
            self.assertEqual([p["id"] for p in problems], ["v1", "v2"])
            self.assertEqual(problems[0]["credit"], VARIANTS["variants"]["credit"])
            path = stub.seen[0][1]
            self.assertIn(f"seed={seed}", path)
            self.assertIn("kinds=x%3A1%2Cpoint%3A1%2Carbitrary%3A1", path)
            self.assertIn("angles=30%2C60%2C120", path)


class SheetsTest(unittest.TestCase):
    def test_sheets_for_a_roster_before_anyone_submits(self):
        problem = {"id": "r1.1", "kind": "point", "text_en": "Rotate 100% of it by 30°",
                   "text_ru": "Повернуть на 30°", "request": {
                       "point": [1, 2, 3], "rotation": {"axis": "x", "angle_deg": 30,
                                                         "through": [5, 5, 5]}}}
        routes = {"/v1/problems/rotation": [(200, {}, {"problems": [problem]})]}
        with Stub(routes) as stub, tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "a.json")
            with open(path, "w") as f:
                json.dump(VARIANTS, f)
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                code = grade.main(["--url", stub.url, "--assignment", path, "--sheets",
                                   "--students", "alice,bob", "--out", tmp])
            self.assertEqual(code, 0)
            seeds = sorted(p.split("seed=")[1].split("&")[0] for _, p, _ in stub.seen)
            self.assertEqual(seeds, sorted(str(core.student_seed("2026-hw3", s))
                                           for s in ("alice", "bob")))
            with open(os.path.join(tmp, "alice", "sheet_en.tex"), encoding="utf-8") as f:
                en = f.read()
            self.assertIn(r"\item[v1] (2 pt) Rotate 100\% of it by 30\ensuremath{^\circ}", en)
            self.assertIn(r"\[ p = \begin{pmatrix}1 \\ 2 \\ 3\end{pmatrix},\quad \text{axis} X,"
                          r"\quad c = \begin{pmatrix}5 \\ 5 \\ 5\end{pmatrix},\quad "
                          r"\theta = 30^\circ \]", en)
            with open(os.path.join(tmp, "bob", "sheet_ru.tex"), encoding="utf-8") as f:
                ru = f.read()
            self.assertIn(r"\usepackage[russian]{babel}", ru)
            self.assertIn("Повернуть на 30", ru)
            sheet = load(os.path.join(tmp, "bob", "sheet.json"))
            self.assertEqual(sheet["seed"], str(core.student_seed("2026-hw3", "bob")))
            self.assertEqual(list(sheet["answers_template"]), ["v1"])


PINNED_ALICE_SEED = 10459581349676710729  # pinned: a change of the derivation changes every variant


def check_stub(body):
    """A /v1/check stand-in: a 422 for any string entry "?", else a correct verdict."""
    answer = body["answer"]
    errors = []
    for part in ("matrix", "point"):
        rows = answer.get(part)
        cells = ([(f"/answer/matrix/{i}/{j}", v) for i, row in enumerate(rows)
                  for j, v in enumerate(row)] if part == "matrix" and rows else
                 [(f"/answer/point/{i}", v) for i, v in enumerate(rows or [])])
        errors += [{"pointer": p, "message": "unexpected '?' at position 1"}
                   for p, v in cells if v == "?"]
    return {"status": 422, "errors": errors} if errors else OK_CHECK


class AnswersTest(unittest.TestCase):
    ITEM = {"id": "1.1", "points": 2, "request": {"point": [1, 0, 0],
                                                  "rotation": {"axis": "z", "angle_deg": 90}}}

    def grade(self, answers, answers_error=None, lang="en"):
        def route(body):
            return check_stub(body)
        with Stub({"/v1/check": [(200, {}, route)]}) as stub:
            stub.routes["/v1/check"] = [(200, {}, route)]
            client = Client(stub.url, log=lambda m: None)
            # a 422 from the stub: route answers 200 with a 422-shaped body; emulate status
            return core.grade_problem(StatusClient(client), {}, self.ITEM, answers,
                                      answers_error, lang), stub.seen

    def test_unreadable_part_is_named_and_the_other_part_is_graded(self):
        m = [[0, -1, 0, 0], [1, "?", 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
        t, seen = self.grade({"1.1": {"matrix": m, "point": [0, 1, 0]}})
        self.assertEqual(len(seen), 2)
        self.assertNotIn("matrix", seen[1][2]["answer"])  # re-checked without the matrix
        self.assertEqual(seen[1][2]["answer"]["point"], [0, 1, 0])
        self.assertIn("The matrix of problem 1.1 could not be read, so it was graded as "
                      "missing:", t["output"])
        self.assertIn('row 2, column 2 of the matrix (you wrote "?"): unexpected', t["output"])
        self.assertIn("unreadable", t["codes"])

    def test_wrong_types_are_told_and_not_sent(self):
        t, seen = self.grade({"1.1": {"matrix": "identity", "point": [0, 1, 0], "pt": 1}})
        self.assertEqual(seen[0][2]["answer"], {"point": [0, 1, 0]})
        self.assertIn("The matrix of problem 1.1 could not be read (it must be a list of "
                      "numbers or expressions, and it is a string), so it was graded as missing.",
                      t["output"])
        self.assertIn('keys that are not graded: "pt"', t["output"])
        t, seen = self.grade({"1.1": [1, 2]})
        self.assertEqual(seen, [])
        self.assertEqual(t["score"], 0)
        self.assertIn("must be an object", t["output"])
        t, _ = self.grade({"1.1": {"matrix": [1, 2, 3]}}, lang="ru")
        self.assertIn("Матрица в задаче 1.1 не прочитана (нужен список не более чем из 8 строк",
                      t["output"])
        t, _ = self.grade({"1.1": {"matrix": [[10 ** 400]]}})
        self.assertIn("(row 1, column 1 of the matrix is not a finite number of at most 15 "
                      "digits)", t["output"])
        t, seen = self.grade({"1.1": {"matrix": [[1, {"x": 1}]], "point": [0, True, 0]}})
        self.assertEqual(seen[0][2]["answer"], {})  # both parts graded as missing
        self.assertIn("(row 1, column 2 of the matrix is an object, not a number or an "
                      "expression)", t["output"])
        self.assertIn("(coordinate y of the point is true/false, not a number", t["output"])

    def test_missing_and_malformed_files(self):
        with tempfile.TemporaryDirectory() as tmp:
            self.assertEqual(core.load_answers(tmp, "en"), ({}, "No answers.json was submitted."))
            with open(os.path.join(tmp, "answers.json"), "w") as f:
                f.write('{"1.1": {"matrix": [[1, 2]')
            answers, error = core.load_answers(tmp, "en")
            self.assertIn("answers.json is not valid JSON (Expecting ',' delimiter, line 1",
                          error)
            with open(os.path.join(tmp, "answers.json"), "w") as f:
                f.write('{"1.1": {"point": [NaN, 0, 0]}}')
            self.assertIn("NaN is not a number JSON allows", core.load_answers(tmp, "en")[1])
            with open(os.path.join(tmp, "answers.json"), "w") as f:
                f.write("[1, 2]")
            self.assertIn("it holds a list", core.load_answers(tmp, "en")[1])
            with open(os.path.join(tmp, "answers.json"), "wb") as f:
                f.write(b"\xff\xfe{")
            self.assertIn("not UTF-8", core.load_answers(tmp, "en")[1])
            with open(os.path.join(tmp, "answers.json"), "w") as f:
                f.write("[" * 100000)
            self.assertIn("answers.json is not valid JSON", core.load_answers(tmp, "en")[1])


class RandomAnswersTest(unittest.TestCase):
    """Whatever a student's answers.json holds, the client grades it without an exception and
    sends the service only lists of numbers and strings."""

    def test_random_documents(self):
        rng = random.Random(7)
        leaves = [0, 1.5, -2, "1/2", "sqrt(3)/2", "?", "", None, True, float("inf"), {}, [],
                  "x" * 300, 10 ** 400]

        def value(depth):
            roll = rng.random()
            if depth > 3 or roll < 0.4:
                return rng.choice(leaves)
            if roll < 0.8:
                return [value(depth + 1) for _ in range(rng.randrange(0, 6))]
            return {rng.choice(["matrix", "point", "m", "1.1"]): value(depth + 1)
                    for _ in range(rng.randrange(0, 3))}

        sent = []

        def route(body):
            sent.append(body["answer"])
            return check_stub(body)
        with Stub({"/v1/check": [(200, {}, route)]}) as stub:
            client = StatusClient(Client(stub.url, log=lambda m: None))
            for n in range(300):
                answers = {"1.1": value(0)} if rng.random() < 0.9 else value(0)
                if not isinstance(answers, dict):
                    answers = {"1.1": answers}
                t = core.grade_problem(client, {}, AnswersTest.ITEM, answers, None,
                                       rng.choice(["en", "ru"]))
                self.assertTrue(t["output"], answers)
                self.assertTrue(0 <= t["score"] <= 2)
        for answer in sent:
            for part, rows in answer.items():
                cells = [c for r in rows for c in r] if part == "matrix" else rows
                self.assertTrue(all(isinstance(c, str) or (isinstance(c, (int, float)) and
                                                           not isinstance(c, bool))
                                    for c in cells), answer)
        self.assertGreater(len(sent), 20)


class StatusClient:
    """Wraps a Client so that a stub body carrying "status" is answered with that status."""

    def __init__(self, client):
        self.client = client

    def call(self, method, path, body=None):
        status, result = self.client.call(method, path, body)
        if isinstance(result, dict) and "status" in result and "errors" in result:
            return result["status"], result
        return status, result


class WordsTest(unittest.TestCase):
    def test_merge_patch_follows_rfc7386(self):
        self.assertEqual(core.merge_patch({"a": 1, "b": {"c": 2, "d": 3}},
                                          {"b": {"c": None, "e": 4}, "f": [1]}),
                         {"a": 1, "b": {"d": 3, "e": 4}, "f": [1]})

    def test_pointers_in_students_words(self):
        self.assertEqual(core.describe_pointer("/answer/matrix/0/3", "en"),
                         "row 1, column 4 of the matrix")
        self.assertEqual(core.describe_pointer("/answer/point/2", "en"),
                         "coordinate z of the point")
        self.assertEqual(core.describe_pointer("/answer/matrix/1/0", "ru"),
                         "строка 2, столбец 1 матрицы")


class FormatsTest(unittest.TestCase):
    GRADED = {"score": 3.0, "max_score": 4.0, "output": "3 of 4 points.", "tests": [
        {"kind": "problem", "id": "1.1", "name": "Problem 1.1: Rotate", "score": 2.0,
         "max_score": 2.0, "passed": True, "output": "Correct.", "codes": [], "lost": [],
         "diff_png": None},
        {"kind": "scene", "id": "s", "name": "Image s: Sphere", "score": 1.0, "max_score": 2.0,
         "passed": False, "output": "Does not match.\n- Gouraud\nPoints lost:\n- -1 pt: x",
         "codes": ["gouraud_for_phong"], "lost": [], "diff_png": b"\x89PNG fake"}]}

    def test_gradescope_results_follow_the_documented_format(self):
        results = formats.gradescope_results(self.GRADED, 0.5, {"student": "a"})
        jsonschema.validate(results, GRADESCOPE_SCHEMA)
        self.assertEqual(results["score"], 3.0)
        self.assertEqual([t["status"] for t in results["tests"]], ["passed", "failed"])
        self.assertEqual(results["tests"][1]["output_format"], "html")
        self.assertIn('src="data:image/png;base64,', results["tests"][1]["output"])
        self.assertIn("<li>Gouraud</li>", results["tests"][1]["output"])

    def test_prairielearn_results_follow_the_documented_format(self):
        results = formats.prairielearn_results(self.GRADED)
        jsonschema.validate(results, PRAIRIELEARN_SCHEMA)
        self.assertEqual(results["score"], 0.75)
        self.assertEqual(results["tests"][1]["images"][0]["url"],
                         "data:image/png;base64,iVBORyBmYWtl")
        invalid = formats.prairielearn_results(self.GRADED, gradable=False, message="bad")
        jsonschema.validate(invalid, PRAIRIELEARN_SCHEMA)
        self.assertEqual(invalid, {"gradable": False, "message": "bad", "tests": []})
        with self.assertRaises(jsonschema.ValidationError):  # the schema can fail
            jsonschema.validate({"score": 1.5}, PRAIRIELEARN_SCHEMA)
        with self.assertRaises(jsonschema.ValidationError):
            jsonschema.validate({"tests": [{"status": "ok"}]}, GRADESCOPE_SCHEMA)


if __name__ == "__main__":
    unittest.main(verbosity=2)
