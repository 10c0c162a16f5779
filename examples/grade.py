#!/usr/bin/env python3
"""Grade a folder of student submissions with a running shadelab service.

    python3 examples/grade.py --url http://127.0.0.1:8080 --assignment examples/assignment.json \
        --submissions examples/submissions --out grades

The submissions folder holds one sub-folder per student. Each may contain
  answers.json  {"<problem id>": {"matrix": [[...4 rows...]], "point": [x, y, z]}, ...}
                (entries are numbers or strings such as "sqrt(3)/2")
  <scene>.png   one PNG per scene the assignment lists (its "file")

The assignment (see examples/assignment.json) lists
  "tolerance"       per-entry tolerance of /v1/check (default 0.001);
  "partial_credit"  false: a problem scores all or nothing; true: points x the check's score;
  "problems"        [{"id", "name", "points", "request": <a /v1/transform body>}], and/or
  "problem_set"     {"variant": 1, "points": 2} to fetch GET /v1/problems/rotation?variant=1;
  "scenes"          [{"id", "name", "points", "file", "kind": "render"|"fill", "request",
                      optional "threshold", "fail_percent", "hard_fail", "aliasing_tolerance"
                      (passed to /v1/compare), and "mistakes": [{"code", "request_patch"
                      (a JSON merge patch of the request), "message"}]}].

Every problem is checked with POST /v1/check and every image with POST /v1/compare. For each
student the script writes <out>/<student>/results.json in Gradescope's format (a top-level
"score" and "tests" with name, score, max_score, status and output), a diff image for every
scene that failed, and it writes <out>/summary.csv and prints a summary table. Each lost point
is explained in words a student understands: the service's diagnosis of the usual mistakes,
the entries that are wrong, and for images the assignment's list of likely mistakes (each
tried by comparing the student's image with the reference of the mistaken request).

Python standard library only. A 503 or 429 answer is retried after its Retry-After (a bounded
number of times); a service that cannot be reached stops the run with a clear message and exit
status 2, before any result is written for the student being graded; an assignment whose own
requests the service refuses stops it with status 3.
"""

import argparse
import base64
import copy
import csv
import email.utils
import http.client
import json
import os
import socket
import sys
import time
import urllib.error
import urllib.parse
import urllib.request

EXIT_OK = 0
EXIT_USAGE = 1
EXIT_SERVICE = 2
EXIT_ASSIGNMENT = 3


class ServiceError(Exception):
    """The service cannot be used (unreachable, overloaded for too long, or misbehaving)."""


class AssignmentError(Exception):
    """The assignment file itself is wrong (the service refused one of its requests)."""


# ---- HTTP -----------------------------------------------------------------------------------


def retry_after_seconds(value, default, cap):
    """Seconds to wait from a Retry-After header (delta-seconds or an HTTP date), capped."""
    if value is None:
        return min(default, cap)
    value = value.strip()
    try:
        return max(0.0, min(float(int(value)), cap))
    except ValueError:
        pass
    try:
        when = email.utils.parsedate_to_datetime(value)
        return max(0.0, min(when.timestamp() - time.time(), cap))
    except (TypeError, ValueError, OverflowError):
        return min(default, cap)


class Client:
    """A small JSON client for the shadelab API."""

    def __init__(self, url, retries=5, max_wait=30.0, timeout=120.0, log=None):
        self.url = url.rstrip("/")
        self.retries = retries
        self.max_wait = max_wait
        self.timeout = timeout
        self.log = log or (lambda message: print(message, file=sys.stderr))

    def call(self, method, path, body=None):
        """Returns (status, parsed JSON body) for any answer the service gives, after retrying
        503 and 429 answers. Raises ServiceError when the service cannot be reached."""
        data = None
        headers = {"Accept": "application/json"}
        if body is not None:
            data = json.dumps(body).encode("utf-8")
            headers["Content-Type"] = "application/json"
        attempt = 0
        resets = 0
        while True:
            request = urllib.request.Request(self.url + path, data=data, headers=headers,
                                             method=method)
            try:
                with urllib.request.urlopen(request, timeout=self.timeout) as response:
                    return response.status, self._parse(response.read(), path)
            except urllib.error.HTTPError as error:
                payload = error.read()
                if error.code in (429, 503) and attempt < self.retries:
                    attempt += 1
                    wait = retry_after_seconds(error.headers.get("Retry-After"),
                                               default=2.0 ** attempt, cap=self.max_wait)
                    self.log(f"grade.py: {method} {path} answered {error.code}; retry "
                             f"{attempt}/{self.retries} in {wait:g} s")
                    time.sleep(wait)
                    continue
                if error.code in (429, 503):
                    raise ServiceError(
                        f"the service at {self.url} is overloaded: {method} {path} still "
                        f"answered {error.code} after {self.retries} retries. Try again later, "
                        f"or allow more with --retries.") from None
                return error.code, self._parse(payload, path, strict=False)
            except (ConnectionResetError, http.client.RemoteDisconnected) as error:
                # A connection dropped mid-request (a restart, a proxy): try again a few times.
                if resets < 2:
                    resets += 1
                    time.sleep(0.5 * resets)
                    continue
                raise ServiceError(f"the connection to {self.url} was lost during "
                                   f"{method} {path}: {error}") from None
            except urllib.error.URLError as error:
                reason = error.reason
                if isinstance(reason, ConnectionRefusedError):
                    reason = "connection refused"
                raise ServiceError(
                    f"cannot reach the shadelab service at {self.url} ({reason}). Is it "
                    f"running? Start it with `shadelab serve --port 8080` and pass "
                    f"--url http://127.0.0.1:8080.") from None
            except (socket.timeout, TimeoutError):
                raise ServiceError(f"{method} {self.url}{path} got no answer within "
                                   f"{self.timeout:g} s") from None
            except OSError as error:
                raise ServiceError(f"cannot talk to {self.url}: {error}") from None

    def _parse(self, raw, path, strict=True):
        try:
            return json.loads(raw.decode("utf-8")) if raw else None
        except (UnicodeDecodeError, json.JSONDecodeError):
            if strict:
                raise ServiceError(f"{self.url}{path} did not answer JSON") from None
            return None


# ---- Words for students ---------------------------------------------------------------------

# What each diagnosis code of POST /v1/check means, told to the student.
DIAGNOSIS_WORDS = {
    "transposed": (
        "Your matrix is the transpose of the expected one: it is written for row vectors "
        "(p' = p*M, translation in the last row), but the problem uses column vectors "
        "(p' = M*p, translation in the last column). Swap rows and columns."),
    "angle_sign": (
        "Your rotation goes the wrong way: the signs of the sine terms are flipped, as for a "
        "rotation by minus the angle. A positive angle turns counter-clockwise when you look "
        "from the positive end of the axis toward the origin (right-handed)."),
    "radians_for_degrees": (
        "The angle was used in the wrong unit: the problem gives degrees, so 60 degrees is "
        "pi/3 radians (cos = 1/2, sin = sqrt(3)/2)."),
    "translation_order": (
        "The translations are in the wrong order. To rotate about a point c, first move c to "
        "the origin, rotate, then move back: T(c)*R*T(-c) for column vectors."),
    "axis_not_normalized": (
        "The rotation axis was not normalized: divide the axis by its length before using it "
        "in the rotation formula (for (0, 3, 4) the unit axis is (0, 0.6, 0.8))."),
}


def fmt_number(value, digits=4):
    if isinstance(value, (int, float)):
        text = f"{value:.{digits}f}".rstrip("0").rstrip(".")
        return "0" if text in ("-0", "") else text
    return json.dumps(value)


def short_name(test_name):
    """'Problem 1.1: Rotate ...' -> 'Problem 1.1'."""
    return test_name.split(":")[0]


def describe_pointer(pointer):
    """'/answer/matrix/1/2' -> 'row 2, column 3 of the matrix' (1-based, as on paper)."""
    parts = pointer.strip("/").split("/")
    if parts and parts[0] == "answer":
        parts = parts[1:]
    if len(parts) == 3 and parts[0] == "matrix":
        try:
            return f"row {int(parts[1]) + 1}, column {int(parts[2]) + 1} of the matrix"
        except ValueError:
            pass
    if len(parts) == 2 and parts[0] == "point":
        try:
            return f"coordinate {'xyz'[int(parts[1])]} of the point"
        except (ValueError, IndexError):
            pass
    if parts == ["matrix"]:
        return "the matrix"
    if parts == ["point"]:
        return "the point"
    return pointer


def resolve_pointer(document, pointer):
    """The value at a JSON pointer (RFC 6901) in `document`, or None."""
    value = document
    for token in pointer.strip("/").split("/") if pointer else []:
        token = token.replace("~1", "/").replace("~0", "~")
        try:
            value = value[int(token)] if isinstance(value, list) else value[token]
        except (KeyError, IndexError, ValueError, TypeError):
            return None
    return value


def problem_messages(problem):
    """The field errors of a problem+json body as readable lines."""
    if not isinstance(problem, dict):
        return ["(no details)"]
    lines = []
    for error in problem.get("errors") or []:
        lines.append(f"{describe_pointer(error.get('pointer', ''))}: {error.get('message', '')}")
    if not lines:
        lines.append(problem.get("detail") or problem.get("title") or "(no details)")
    return lines


def blames(problem, prefixes):
    """True when every field error of `problem` points into one of `prefixes`."""
    errors = (problem or {}).get("errors") or []
    return bool(errors) and all(
        any(str(e.get("pointer", "")).startswith(p) for p in prefixes) for e in errors)


def merge_patch(target, patch):
    """RFC 7386 JSON merge patch."""
    if not isinstance(patch, dict):
        return copy.deepcopy(patch)
    result = copy.deepcopy(target) if isinstance(target, dict) else {}
    for key, value in patch.items():
        if value is None:
            result.pop(key, None)
        else:
            result[key] = merge_patch(result.get(key), value)
    return result


# ---- Grading --------------------------------------------------------------------------------


def test_entry(name, score, max_score, output):
    return {
        "name": name,
        "score": score,
        "max_score": max_score,
        "status": "passed" if score >= max_score else "failed",
        "output": output,
        "visibility": "visible",
    }


def grade_problem(client, assignment, item, answers, answers_error):
    points = float(item.get("points", 1))
    name = f"Problem {item['id']}: {item.get('name') or item.get('text_en') or ''}".rstrip(": ")
    if answers_error:
        return test_entry(name, 0.0, points, answers_error), []
    answer = answers.get(item["id"])
    if not isinstance(answer, dict) or not any(k in answer for k in ("matrix", "point")):
        return test_entry(name, 0.0, points,
                          f"No answer to problem {item['id']} was found in answers.json "
                          f"(expected {{\"{item['id']}\": {{\"matrix\": [...], "
                          f"\"point\": [...]}}}})."), ["missing"]
    body = {
        "problem": item["request"],
        "answer": {k: answer[k] for k in ("matrix", "point") if k in answer},
        "tolerance": float(assignment.get("tolerance", 1e-3)),
    }
    status, result = client.call("POST", "/v1/check", body)
    if status in (400, 413, 422) and blames(result, ("/answer",)):
        lines = [f"Your answer to problem {item['id']} could not be read:"]
        for error in result.get("errors") or []:
            pointer = str(error.get("pointer", ""))
            wrote = resolve_pointer(body, pointer)
            lines.append(f"  - {describe_pointer(pointer)}"
                         + (f" (you wrote {json.dumps(wrote)})" if wrote is not None else "")
                         + f": {error.get('message', '')}")
        lines.append("Write each entry as a number or an expression such as \"sqrt(3)/2\", "
                     "the matrix as 4 rows of 4 entries and the point as [x, y, z].")
        return test_entry(name, 0.0, points, "\n".join(lines)), ["unreadable"]
    if status != 200 or not isinstance(result, dict):
        raise AssignmentError(f"POST /v1/check for problem {item['id']} answered {status}: "
                              + "; ".join(problem_messages(result)))

    if result.get("correct"):
        return test_entry(name, points, points, "Correct: the matrix and the point match."), []

    fraction = float(result.get("score", 0.0))
    score = round(points * fraction, 2) if assignment.get("partial_credit") else 0.0
    wrong = result.get("entries_wrong") or []
    lines = [f"Not correct ({len(wrong)} "
             f"entr{'y' if len(wrong) == 1 else 'ies'} off by more than "
             f"{fmt_number(body['tolerance'])}): {fmt_number(score)} of "
             f"{fmt_number(points)} points."]
    codes = []
    for diagnosis in result.get("diagnosis") or []:
        code = diagnosis.get("code", "")
        codes.append(code)
        lines.append("- " + DIAGNOSIS_WORDS.get(code, diagnosis.get("message", code)))
    if not codes:
        lines.append("- None of the usual mistakes (transposed matrix, angle sign, radians, "
                     "order of the translations, axis not normalized) explains it: recompute "
                     "the matrices step by step and multiply them in the order they act.")
    shown = wrong[:8]
    if shown:
        lines.append("Entries that differ:")
        for entry in shown:
            lines.append(f"  {describe_pointer(entry.get('pointer', ''))}: expected "
                         f"{fmt_number(entry.get('expected'))}, you wrote "
                         f"{fmt_number(entry.get('got'))}")
        if len(wrong) > len(shown):
            lines.append(f"  ... and {len(wrong) - len(shown)} more")
    return test_entry(name, score, points, "\n".join(lines)), codes


COMPARE_OPTIONS = ("threshold", "fail_percent", "hard_fail", "aliasing_tolerance")


def grade_scene(client, scene, student_dir, student_out):
    points = float(scene.get("points", 1))
    name = f"Image {scene['id']}: {scene.get('name', scene['file'])}"
    path = os.path.join(student_dir, scene["file"])
    try:
        with open(path, "rb") as f:
            png = f.read()
    except OSError:
        return test_entry(name, 0.0, points,
                          f"No image {scene['file']} was submitted."), ["missing"]

    options = {k: scene[k] for k in COMPARE_OPTIONS if k in scene}
    candidate = base64.b64encode(png).decode("ascii")

    def compare(request):
        body = {"kind": scene["kind"], "request": request, "candidate_png_base64": candidate}
        body.update(options)
        return client.call("POST", "/v1/compare", body)

    status, result = compare(scene["request"])
    if status in (413, 422) and blames(result, ("/candidate_png_base64",)):
        lines = [f"Your image {scene['file']} could not be compared with the reference:"]
        for error in result.get("errors") or [{"message": result.get("detail", "")}]:
            message = str(error.get("message", ""))
            lines.append("  - it " + message if message.startswith("is ") else "  - " + message)
        return test_entry(name, 0.0, points, "\n".join(lines)), ["unreadable"]
    if status != 200 or not isinstance(result, dict):
        raise AssignmentError(f"POST /v1/compare for scene {scene['id']} answered {status}: "
                              + "; ".join(problem_messages(result)))

    if result.get("pass"):
        return test_entry(name, points, points,
                          f"Matches the reference (largest difference "
                          f"{fmt_number(result.get('max_error'))}, "
                          f"{fmt_number(result.get('percent_failed'), 2)}% of the pixels over "
                          f"the threshold)."), []

    threshold = result.get("threshold", options.get("threshold", 0.02))
    allowed = result.get("fail_percent", options.get("fail_percent", 0.5))
    lines = [f"Your image does not match the reference: "
             f"{fmt_number(result.get('percent_failed'), 2)}% of the pixels differ by more than "
             f"{fmt_number(threshold)} (at most {fmt_number(allowed)}% may)."]
    where = result.get("max_error_pixel")
    if where:
        lines.append(f"The largest difference is {fmt_number(result.get('max_error'))} "
                     f"(on a 0..1 scale) at pixel ({where[0]}, {where[1]}), counted from "
                     f"the top-left corner.")
    diff = result.get("diff_png_base64")
    if diff:
        diff_name = f"{scene['id']}_diff.png"
        with open(os.path.join(student_out, diff_name), "wb") as f:
            f.write(base64.b64decode(diff))
        lines.append(f"See {diff_name}: red to white pixels are wrong, blue ones differ a "
                     f"little but within tolerance, green ones were accepted as edge aliasing.")

    # Which likely mistake explains it: the image matches the reference of the mistaken request.
    codes = []
    for mistake in scene.get("mistakes") or []:
        m_status, m_result = compare(merge_patch(scene["request"], mistake["request_patch"]))
        if m_status == 200 and isinstance(m_result, dict) and m_result.get("pass"):
            codes.append(mistake.get("code", "mistake"))
            lines.append("- " + mistake["message"])
            break
    if not codes and scene.get("mistakes"):
        lines.append("- It matches none of the usual mistakes for this scene either: check the "
                     "scene's parameters (camera, lights, materials) against the assignment.")
    return test_entry(name, 0.0, points, "\n".join(lines)), codes


def load_problem_items(client, assignment):
    """The assignment's problems: listed inline, or fetched as a lecture problem set."""
    items = list(assignment.get("problems") or [])
    problem_set = assignment.get("problem_set")
    if problem_set:
        query = urllib.parse.urlencode({k: v for k, v in problem_set.items() if k != "points"})
        status, result = client.call("GET", "/v1/problems/rotation?" + query)
        if status != 200 or not isinstance(result, dict):
            raise AssignmentError(f"GET /v1/problems/rotation?{query} answered {status}: "
                                  + "; ".join(problem_messages(result)))
        for p in result.get("problems", []):
            items.append({"id": p["id"], "name": p.get("text_en", ""),
                          "points": problem_set.get("points", 1), "request": p["request"]})
    return items


def load_answers(student_dir):
    path = os.path.join(student_dir, "answers.json")
    try:
        with open(path, encoding="utf-8") as f:
            answers = json.load(f)
    except FileNotFoundError:
        return {}, "No answers.json was submitted."
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        return {}, f"answers.json is not valid JSON ({error}); no answer could be read."
    if not isinstance(answers, dict):
        return {}, "answers.json must hold an object {\"<problem id>\": {...}}."
    return answers, None


def grade_student(client, assignment, items, student_dir, student_out):
    started = time.monotonic()
    os.makedirs(student_out, exist_ok=True)
    answers, answers_error = load_answers(student_dir)
    tests, codes = [], {}
    for item in items:
        entry, found = grade_problem(client, assignment, item, answers, answers_error)
        tests.append(entry)
        codes[entry["name"]] = found
    for scene in assignment.get("scenes") or []:
        entry, found = grade_scene(client, scene, student_dir, student_out)
        tests.append(entry)
        codes[entry["name"]] = found
    score = round(sum(t["score"] for t in tests), 2)
    max_score = round(sum(t["max_score"] for t in tests), 2)
    lost = [t for t in tests if t["score"] < t["max_score"]]
    summary = f"{fmt_number(score)} of {fmt_number(max_score)} points."
    if lost:
        summary += " Points were lost on: " + ", ".join(short_name(t["name"]) for t in lost) + "."
    results = {
        "score": score,
        "output": summary,
        "execution_time": round(time.monotonic() - started, 3),
        "visibility": "visible",
        "tests": tests,
    }
    with open(os.path.join(student_out, "results.json"), "w", encoding="utf-8") as f:
        json.dump(results, f, indent=2, ensure_ascii=False)
        f.write("\n")
    return results


def write_summary(out_dir, rows, test_names):
    with open(os.path.join(out_dir, "summary.csv"), "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(["student"] + [short_name(n) for n in test_names] +
                        ["score", "max_score"])
        for student, results in rows:
            by_name = {t["name"]: t["score"] for t in results["tests"]}
            max_score = sum(t["max_score"] for t in results["tests"])
            writer.writerow([student] + [fmt_number(by_name.get(n, 0)) for n in test_names] +
                            [fmt_number(results["score"]), fmt_number(max_score)])

    # The same table for people, on stdout.
    table = [["student"] + [short_name(n) for n in test_names] + ["total"]]
    for student, results in rows:
        by_name = {t["name"]: t for t in results["tests"]}
        cells = [student]
        for n in test_names:
            t = by_name.get(n)
            cells.append(f"{fmt_number(t['score'])}/{fmt_number(t['max_score'])}" if t else "-")
        max_score = sum(t["max_score"] for t in results["tests"])
        cells.append(f"{fmt_number(results['score'])}/{fmt_number(max_score)}")
        table.append(cells)
    widths = [max(len(r[i]) for r in table) for i in range(len(table[0]))]
    for k, r in enumerate(table):
        print("  ".join(c.ljust(widths[0]) if i == 0 else c.rjust(widths[i])
                        for i, c in enumerate(r)))
        if k == 0:
            print("-" * (sum(widths) + 2 * (len(widths) - 1)))


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Grade student submissions with a shadelab service (POST /v1/check and "
                    "/v1/compare) and write Gradescope results.json files.")
    parser.add_argument("--url", required=True, help="service URL, e.g. http://127.0.0.1:8080")
    parser.add_argument("--assignment", required=True, help="assignment JSON file")
    parser.add_argument("--submissions", required=True,
                        help="folder with one sub-folder per student")
    parser.add_argument("--out", required=True, help="folder for results (created)")
    parser.add_argument("--retries", type=int, default=5,
                        help="retries of a 503/429 answer (default 5)")
    parser.add_argument("--max-wait", type=float, default=30.0,
                        help="longest wait between retries in seconds (default 30)")
    parser.add_argument("--timeout", type=float, default=120.0,
                        help="seconds to wait for one answer (default 120)")
    args = parser.parse_args(argv)

    try:
        with open(args.assignment, encoding="utf-8") as f:
            assignment = json.load(f)
    except (OSError, json.JSONDecodeError) as error:
        print(f"grade.py: cannot read the assignment {args.assignment}: {error}", file=sys.stderr)
        return EXIT_USAGE
    if not os.path.isdir(args.submissions):
        print(f"grade.py: {args.submissions} is not a folder", file=sys.stderr)
        return EXIT_USAGE
    students = sorted(d for d in os.listdir(args.submissions)
                      if not d.startswith(".") and
                      os.path.isdir(os.path.join(args.submissions, d)))
    if not students:
        print(f"grade.py: no student folders in {args.submissions}", file=sys.stderr)
        return EXIT_USAGE

    client = Client(args.url, retries=args.retries, max_wait=args.max_wait, timeout=args.timeout)
    os.makedirs(args.out, exist_ok=True)
    rows = []
    try:
        items = load_problem_items(client, assignment)
        for student in students:
            results = grade_student(client, assignment, items,
                                    os.path.join(args.submissions, student),
                                    os.path.join(args.out, student))
            rows.append((student, results))
    except ServiceError as error:
        print(f"grade.py: {error}", file=sys.stderr)
        if rows:
            print(f"grade.py: graded {len(rows)} of {len(students)} students before that",
                  file=sys.stderr)
        return EXIT_SERVICE
    except AssignmentError as error:
        print(f"grade.py: the assignment {args.assignment} has a request the service refuses: "
              f"{error}", file=sys.stderr)
        return EXIT_ASSIGNMENT

    test_names = [t["name"] for t in rows[0][1]["tests"]]
    write_summary(args.out, rows, test_names)
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
