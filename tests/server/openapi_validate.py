#!/usr/bin/env python3
"""Holds server/openapi.json and the running service to each other, with an independent validator
(python3-jsonschema, JSON Schema 2020-12, the dialect of OpenAPI 3.1).

It starts `shadelab serve --port 0`, sends every case below over HTTP/1.1 and checks:
- every request body against the operation's request schema (a case says whether the service
  should accept it: `request_valid`, by default true for answers below 400);
- every response against the document: the status is listed for the operation (or, for the
  statuses the `default` response describes, covered by it), the content type is listed, a JSON
  body validates against its schema, a PNG starts with the PNG signature;
- every component schema against the 2020-12 meta-schema.

The cases: every request file of examples/ (POSTed as PNG and as the JSON envelope, and as a job
whose status and result are fetched), the samples in tests/server/openapi_samples/*.json, and
files of exchanges that other tests recorded (SHADELAB_EXCHANGE_DIR, see test_client.h).

A sample file is a JSON list of cases:
  {"name": "...", "method": "POST", "path": "/v1/fill", "headers": {"Accept": "..."},
   "body": <JSON> | "raw_body": "<text>", "status": 422, "request_valid": false}
(`request_valid` defaults to true unless the status is 413 or 422: set it where the body alone
decides the answer but no schema can say so, e.g. a base64 string that does not decode.)
To cover a new route or field, add a case there (or an example file under examples/).
"""

import argparse
import base64
import glob
import http.client
import json
import os
import re
import subprocess
import sys
import time
import warnings

warnings.filterwarnings("ignore", category=DeprecationWarning)
import jsonschema  # noqa: E402

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
# The statuses the `default` response of every operation describes (errors any route can give).
DEFAULT_STATUSES = {400, 408, 413, 431, 503, 505}
METHODS = {"get", "put", "post", "delete", "patch", "head", "options", "trace"}


class Spec:
    def __init__(self, path):
        with open(path, encoding="utf-8") as f:
            self.doc = json.load(f)
        self.resolver = jsonschema.RefResolver.from_schema(self.doc)
        self.formats = jsonschema.FormatChecker()
        self.routes = []
        for template, item in self.doc["paths"].items():
            rx = "^" + re.sub(r"\\\{[^}]+\\\}", "[^/]+", re.escape(template)) + "$"
            self.routes.append((re.compile(rx), template, item))

    def deref(self, node):
        while isinstance(node, dict) and "$ref" in node and len(node) == 1:
            _, node = self.resolver.resolve(node["$ref"])
        return node

    def errors(self, schema, value):
        v = jsonschema.Draft202012Validator(schema, resolver=self.resolver,
                                            format_checker=self.formats)
        return sorted(v.iter_errors(value), key=lambda e: list(e.absolute_path))

    def operation(self, method, path):
        for rx, template, item in self.routes:
            if rx.match(path):
                return template, item.get(method.lower())
        return None, None

    def check_schemas(self):
        problems = []
        meta = jsonschema.Draft202012Validator
        for name, schema in self.doc["components"]["schemas"].items():
            try:
                meta.check_schema(schema)
            except jsonschema.SchemaError as e:
                problems.append(f"components/schemas/{name}: {e.message}")
        return problems


class Checker:
    def __init__(self, spec):
        self.spec = spec
        self.failures = []
        self.checked = 0

    def fail(self, case, message):
        self.failures.append(f"{case}: {message}")

    def check_request(self, name, method, path, body, expect_valid):
        template, op = self.spec.operation(method, path)
        if op is None or body is None or "requestBody" not in op:
            return
        schema = self.spec.deref(op["requestBody"])["content"]["application/json"]["schema"]
        errs = self.spec.errors(schema, body)
        if expect_valid and errs:
            e = errs[0]
            self.fail(name, f"request refused by the schema of {method} {template} at "
                            f"/{'/'.join(map(str, e.absolute_path))}: {e.message[:300]}")
        elif not expect_valid and not errs:
            self.fail(name, f"request accepted by the schema of {method} {template} although "
                            f"the service refuses it")

    def check_response(self, name, method, path, status, headers, data):
        self.checked += 1
        template, op = self.spec.operation(method, path)
        if template is None:
            if status != 404:
                self.fail(name, f"{status} for a path the document does not have")
            return
        if op is None:
            if status != 405:
                self.fail(name, f"{status} for {method}, which {template} does not document")
            return
        responses = op["responses"]
        response = responses.get(str(status))
        if response is None:
            if status in DEFAULT_STATUSES and "default" in responses:
                response = responses["default"]
            else:
                self.fail(name, f"{method} {template} does not document status {status}")
                return
        response = self.spec.deref(response)
        content = response.get("content")
        ctype = headers.get("content-type", "").split(";")[0].strip().lower()
        if method == "HEAD" or status in (204, 304):
            if data:
                self.fail(name, f"{status} to {method} carries {len(data)} body bytes")
            if status in (204, 304) and "content-length" in headers:
                self.fail(name, f"{status} carries Content-Length")
            return
        if not content:
            if data:
                self.fail(name, f"{method} {template} {status} documents no content, got {ctype}")
            return
        if ctype not in content:
            self.fail(name, f"{method} {template} {status}: content type {ctype!r} is not "
                            f"documented ({', '.join(content)})")
            return
        schema = content[ctype].get("schema", {})
        if ctype == "image/png":
            if not data.startswith(PNG_SIGNATURE):
                self.fail(name, "image/png body is not a PNG")
            return
        if ctype.endswith("json"):
            try:
                value = json.loads(data)
            except ValueError as e:
                self.fail(name, f"{ctype} body is not JSON: {e}")
                return
            for e in self.spec.errors(schema, value)[:3]:
                self.fail(name, f"{method} {template} {status} response at "
                                f"/{'/'.join(map(str, e.absolute_path))}: {e.message[:300]}")
            if ctype == "application/problem+json" and value.get("status") != status:
                self.fail(name, f"problem status {value.get('status')} != HTTP status {status}")


class Service:
    def __init__(self, exe, args):
        self.proc = subprocess.Popen([exe, "serve", "--host", "127.0.0.1", "--port", "0",
                                      "--no-access-log"] + args,
                                     stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        line = self.proc.stdout.readline()
        self.port = json.loads(line)["port"]
        self.conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)

    def request(self, method, path, body=None, headers=None):
        headers = dict(headers or {})
        if body is not None and not any(k.lower() == "content-type" for k in headers):
            headers["Content-Type"] = "application/json"
        for attempt in range(2):
            try:
                self.conn.request(method, path, body=body, headers=headers)
                r = self.conn.getresponse()
                data = r.read()
                return r.status, {k.lower(): v for k, v in r.getheaders()}, data
            except (http.client.RemoteDisconnected, ConnectionResetError, BrokenPipeError):
                # The server closes after some errors (a second Content-Length ...): reconnect.
                self.conn.close()
                self.conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)
                if attempt:
                    raise
        raise AssertionError("unreachable")

    def stop(self):
        self.conn.close()
        self.proc.terminate()
        try:
            self.proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            self.proc.kill()


def run_case(svc, chk, case):
    name = case.get("name", case["path"])
    method = case.get("method", "GET")
    body_json = case.get("body")
    if "raw_body" in case:
        body = case["raw_body"].encode()
    elif body_json is not None:
        body = json.dumps(body_json).encode()
    else:
        body = None
    status, headers, data = svc.request(method, case["path"], body, case.get("headers"))
    if "status" in case and status != case["status"]:
        chk.fail(name, f"status {status}, the case expects {case['status']}: {data[:200]!r}")
    if body_json is not None:
        chk.check_request(name, method, case["path"].split("?")[0], body_json,
                          case.get("request_valid", status not in (413, 422)))
    chk.check_response(name, method, case["path"].split("?")[0], status, headers, data)
    return status, headers, data


def wait_job(svc, chk, name, job_id):
    # Bounded by count, not by a sleep: each poll is one kept-alive request, well under a
    # millisecond, and the sample jobs finish in a few.
    path = f"/v1/jobs/{job_id}"
    state = None
    for _ in range(100000):
        status, headers, data = svc.request("GET", path)
        chk.check_response(name + " status", "GET", path, status, headers, data)
        state = json.loads(data).get("status") if status == 200 else None
        if state in ("succeeded", "failed", "canceled"):
            break
    return state


def example_cases(source):
    routes = {"fill": "/v1/fill", "render": "/v1/render", "transform": "/v1/transform"}
    for folder, route in routes.items():
        for path in sorted(glob.glob(os.path.join(source, "examples", folder, "*.json"))):
            with open(path, encoding="utf-8") as f:
                body = json.load(f)
            if folder == "transform" and "answer" in body:
                yield os.path.relpath(path, source), "/v1/check", "check", body
            else:
                yield os.path.relpath(path, source), route, folder, body


def recorded_cases(directory):
    for path in sorted(glob.glob(os.path.join(directory, "*.jsonl"))):
        with open(path, encoding="utf-8") as f:
            for n, line in enumerate(f):
                yield f"{os.path.basename(path)}:{n + 1}", json.loads(line)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--recorded", help="a folder of recorded exchanges (*.jsonl)")
    args = ap.parse_args()

    spec = Spec(os.path.join(args.source, "server", "openapi.json"))
    chk = Checker(spec)
    chk.failures += spec.check_schemas()
    svc = Service(args.exe, [])
    try:
        # ---- The examples: synchronous, as the envelope, and as jobs -----------------------
        for name, route, kind, body in example_cases(args.source):
            status, _, _ = run_case(svc, chk, {"name": name, "method": "POST", "path": route,
                                                "body": body, "status": 200})
            if kind in ("fill", "render"):
                run_case(svc, chk, {"name": name + " (envelope)", "method": "POST",
                                    "path": route, "body": body, "status": 200,
                                    "headers": {"Accept": "application/json"}})
            job = {"kind": kind, "request": body}
            status, headers, data = run_case(svc, chk, {"name": name + " (job)", "method": "POST",
                                                        "path": "/v1/jobs", "body": job,
                                                        "status": 202})
            if status != 202:
                continue
            job_id = json.loads(data)["id"]
            state = wait_job(svc, chk, name + " (job)", job_id)
            if state != "succeeded":
                chk.fail(name, f"job ended {state}")
            for accept in ("image/png", "application/json"):
                run_case(svc, chk, {"name": name + " (job result)",
                                    "path": f"/v1/jobs/{job_id}/result",
                                    "headers": {"Accept": accept}, "status": 200})
                if kind not in ("fill", "render"):
                    break
            run_case(svc, chk, {"name": name + " (job cancel)", "method": "POST",
                                "path": f"/v1/jobs/{job_id}/cancel", "status": 409})
            run_case(svc, chk, {"name": name + " (job delete)", "method": "DELETE",
                                "path": f"/v1/jobs/{job_id}", "status": 204})
        # ---- The samples -------------------------------------------------------------------
        samples = sorted(glob.glob(os.path.join(args.source, "tests", "server",
                                                "openapi_samples", "*.json")))
        for path in samples:
            with open(path, encoding="utf-8") as f:
                for case in json.load(f):
                    case.setdefault("name", os.path.basename(path) + ": " + case["path"])
                    run_case(svc, chk, case)
        # ---- HEAD on every GET route without a path parameter --------------------------------
        def head_query(template):
            if "problems" in template:
                return "?variant=1"
            if template.endswith(".png"):  # {"width": 4, "height": 4}, deflated, base64url
                return "?scene=eNqrVirPTCnJULJSMNFRUMpIzUzPKAFxagFkoweC"
            return ""

        for template, item in spec.doc["paths"].items():
            if "get" in item and "{" not in template:
                run_case(svc, chk, {"name": "HEAD " + template, "method": "HEAD",
                                    "path": template + head_query(template), "status": 200})
    finally:
        svc.stop()
    # ---- Exchanges other tests recorded -----------------------------------------------------
    if args.recorded and os.path.isdir(args.recorded):
        for name, ex in recorded_cases(args.recorded):
            data = base64.b64decode(ex["response_body_base64"])
            chk.check_response(name + " " + ex["method"] + " " + ex["target"], ex["method"],
                               ex["target"].split("?")[0], ex["status"], ex["headers"], data)

    print(f"{chk.checked} responses checked against server/openapi.json")
    for f in chk.failures:
        print("FAIL", f)
    if chk.checked < 50:
        print("FAIL: fewer than 50 responses checked")
        return 1
    return 1 if chk.failures else 0


if __name__ == "__main__":
    sys.exit(main())
