"""Grading one student's work with the shadelab service, in a form every front end shares
(examples/grade.py for a whole class, the Gradescope and PrairieLearn bundles for one
submission). Standard library only."""

import base64
import copy
import hashlib
import json
import math
import os
import urllib.parse

from . import schema as jsonschema_lite
from .service import ServiceError  # noqa: F401  (re-exported for the front ends)
from .texts import kind_of, text

HERE = os.path.dirname(os.path.abspath(__file__))
SCHEMA_PATH = os.path.join(HERE, "assignment.schema.json")
COMPARE_OPTIONS = ("threshold", "fail_percent", "hard_fail", "aliasing_tolerance")
ANSWERS_FILE = "answers.json"
MAX_ANSWERS_BYTES = 1 << 20
MAX_SIDE = 8  # the longest row and matrix the service reads (it names other shapes)


class AssignmentError(Exception):
    """The assignment is wrong: invalid against its schema, or refused by the service. `errors`
    holds (JSON pointer, reason) pairs."""

    def __init__(self, message, errors=()):
        super().__init__(message)
        self.errors = list(errors)


# ---- The assignment -------------------------------------------------------------------------


def load_schema():
    with open(SCHEMA_PATH, encoding="utf-8") as f:
        return json.load(f)


def check_assignment(assignment):
    """The assignment's errors as (pointer, reason): its JSON Schema, then what a schema cannot
    say (ids unique across problems and scenes)."""
    errors = jsonschema_lite.validate(assignment, load_schema())
    if errors:
        return errors
    seen = {}
    for key in ("problems", "scenes"):
        for i, item in enumerate(assignment.get(key) or []):
            where = f"/{key}/{i}/id"
            if item["id"] in seen:
                errors.append((where, f"repeats the id {item['id']!r} of {seen[item['id']]}"))
            seen.setdefault(item["id"], where)
    files = {}
    for i, scene in enumerate(assignment.get("scenes") or []):
        if scene["file"] in files or scene["file"] == ANSWERS_FILE:
            errors.append((f"/scenes/{i}/file", f"repeats the file name {scene['file']!r}"))
        files.setdefault(scene["file"], i)
        codes = {}
        for j, mistake in enumerate(scene.get("mistakes") or []):
            if mistake["code"] in codes:
                first = codes[mistake["code"]]
                errors.append((f"/scenes/{i}/mistakes/{j}/code",
                               f"repeats the code of /scenes/{i}/mistakes/{first}"))
            codes.setdefault(mistake["code"], j)
    return errors


def load_assignment(path):
    """(assignment, None) or (None, [(pointer, reason)]) for a file that is not valid."""
    try:
        with open(path, encoding="utf-8") as f:
            raw = f.read()
    except OSError as error:
        return None, [("", f"cannot be read: {error.strerror or error}")]
    except UnicodeDecodeError:
        return None, [("", "is not UTF-8 text")]
    try:
        assignment = json.loads(raw)
    except json.JSONDecodeError as error:
        return None, [("", f"is not valid JSON: {error.msg} at line {error.lineno}, "
                           f"column {error.colno}")]
    errors = check_assignment(assignment)
    return (None, errors) if errors else (assignment, None)


def student_seed(salt, student):
    """The seed of a student's variant: the first 8 bytes, big-endian, of SHA-256 over the
    UTF-8 bytes of salt + "\\n" + student id (0 .. 2^64 - 1, the same on every machine)."""
    digest = hashlib.sha256((salt + "\n" + student).encode("utf-8")).digest()
    return int.from_bytes(digest[:8], "big")


def filters_query(filters):
    """GET /v1/problems/rotation query parameters for the assignment's `filters`."""
    query = {}
    filters = filters or {}
    if "counts" in filters:
        query["kinds"] = ",".join(f"{k}:{n}" for k, n in filters["counts"].items())
    elif "kinds" in filters:
        query["kinds"] = ",".join(filters["kinds"])
    if "angles_deg" in filters:
        query["angles"] = ",".join(str(int(a)) for a in filters["angles_deg"])
    if "count" in filters and "counts" not in filters:
        query["count"] = int(filters["count"])
    return query


def _problem_items(result, points, credit, id_of):
    items = []
    for k, p in enumerate(result.get("problems") or [], start=1):
        items.append({"id": id_of(k, p), "points": points, "credit": credit,
                      "request": p["request"], "text_en": p.get("text_en", ""),
                      "text_ru": p.get("text_ru", ""), "kind": p.get("kind"),
                      "service_id": p.get("id")})
    return items


def fetch_problems(client, query, where):
    status, result = client.call("GET", "/v1/problems/rotation?" + urllib.parse.urlencode(query))
    if status != 200 or not isinstance(result, dict):
        raise AssignmentError(f"GET /v1/problems/rotation?{urllib.parse.urlencode(query)} "
                              f"answered {status}", service_errors(result, where))
    return result


def shared_problems(client, assignment):
    """The problems every student gets: the inline list, then the problem set."""
    default_credit = assignment.get("credit")
    items = []
    for p in assignment.get("problems") or []:
        item = dict(p)
        item.setdefault("points", 1)
        item.setdefault("credit", default_credit)
        item["text_en"] = p.get("name", "")
        item["text_ru"] = p.get("name_ru", p.get("name", ""))
        items.append(item)
    problem_set = assignment.get("problem_set")
    if problem_set:
        if "variant" in problem_set:
            query = {"variant": problem_set["variant"]}
        else:
            query = {"seed": problem_set["seed"]}
            if "count" in problem_set:
                query["count"] = problem_set["count"]
            query.update(filters_query(problem_set.get("filters")))
        result = fetch_problems(client, query, "/problem_set")
        items += _problem_items(result, problem_set.get("points", 1),
                                problem_set.get("credit", default_credit),
                                lambda k, p: p["id"])
    return items


def student_problems(client, assignment, shared, student):
    """Every problem of one student: the shared ones, then the student's variant."""
    return students_problems(client, assignment, shared, [student])[0]


def students_problems(client, assignment, shared, students):
    """[(problems, seed)] of several students; their variants' GETs go out together
    (client.call_many, pipelined) when the client can."""
    variants = assignment.get("variants")
    if not variants:
        return [(list(shared), None) for _ in students]
    seeds = [student_seed(variants["salt"], s) for s in students]
    paths = []
    for seed in seeds:
        query = {"seed": seed}
        query.update(filters_query(variants.get("filters")))
        paths.append("/v1/problems/rotation?" + urllib.parse.urlencode(query))
    call_many = getattr(client, "call_many", None)
    answers = (call_many([("GET", path, None) for path in paths]) if call_many
               else [client.call("GET", path) for path in paths])
    prefix = variants.get("id_prefix", "v")
    out = []
    for path, seed, (status, result) in zip(paths, seeds, answers):
        if status != 200 or not isinstance(result, dict):
            raise AssignmentError(f"GET {path} answered {status}",
                                  service_errors(result, "/variants"))
        out.append((list(shared) + _problem_items(
            result, variants.get("points", 1), variants.get("credit", assignment.get("credit")),
            lambda k, p: f"{prefix}{k}"), seed))
    return out


def service_errors(result, where=""):
    """The field errors of a problem+json body as (pointer, reason)."""
    if not isinstance(result, dict):
        return [(where, "the service answered without details")]
    errors = [(where + str(e.get("pointer", "")), str(e.get("message", "")))
              for e in result.get("errors") or [] if isinstance(e, dict)]
    return errors or [(where, str(result.get("detail") or result.get("title") or
                                  "refused by the service"))]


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


# ---- Words ----------------------------------------------------------------------------------


def fmt(value, digits=4):
    """A number as a person writes it: at most `digits` decimals, no trailing zeros."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return json.dumps(value, ensure_ascii=False)
    out = f"{value:.{digits}f}".rstrip("0").rstrip(".")
    return "0" if out in ("-0", "") else out


def describe_pointer(pointer, lang):
    """'/answer/matrix/1/2' -> 'row 2, column 3 of the matrix' (1-based, as on paper)."""
    parts = pointer.strip("/").split("/")
    if parts and parts[0] == "answer":
        parts = parts[1:]
    try:
        if len(parts) == 3 and parts[0] == "matrix":
            return text(lang, "where_matrix", row=int(parts[1]) + 1, col=int(parts[2]) + 1)
        if len(parts) == 2 and parts[0] == "point":
            return text(lang, "where_point", axis="xyz"[int(parts[1])])
    except (ValueError, IndexError):
        pass
    if len(parts) == 1 and parts[0] in ("matrix", "point"):
        return text(lang, parts[0])
    return pointer


def resolve_pointer(document, pointer):
    value = document
    for token in pointer.strip("/").split("/") if pointer else []:
        token = token.replace("~1", "/").replace("~0", "~")
        try:
            value = value[int(token)] if isinstance(value, list) else value[token]
        except (KeyError, IndexError, ValueError, TypeError):
            return None
    return value


def test_result(kind, item_id, name, points, score, lines, codes=(), lost=(), diff_png=None,
                lang="en"):
    score = round(max(0.0, min(points, score)), 4)
    title = text(lang, "problem" if kind == "problem" else "image", id=item_id)
    return {"kind": kind, "id": item_id, "name": f"{title}: {name}" if name else title,
            "score": score, "max_score": points, "passed": score >= points,
            "output": "\n".join(lines), "codes": list(codes), "lost": list(lost),
            "diff_png": diff_png}


# ---- Problems -------------------------------------------------------------------------------


def _answer_for(item, answers, answers_error, lang):
    """(answer to send or None when there is nothing to send, notes for the student, whether
    something could not be read)."""
    if answers_error:
        return None, [answers_error], True
    answer = answers.get(item["id"])
    if answer is None:
        return None, [text(lang, "no_answer", id=item["id"])], False
    if not isinstance(answer, dict):
        return None, [text(lang, "answer_not_object", id=item["id"],
                           kind=kind_of(answer, lang))], True
    notes, broken = [], False
    unknown = sorted(k for k in answer if k not in ("matrix", "point"))
    if unknown:
        notes.append(text(lang, "answer_unknown_keys", id=item["id"],
                          keys=", ".join(json.dumps(k) for k in unknown)))
    sent = {}
    for part in ("matrix", "point"):
        if part not in answer:
            continue
        if part == "point" and "point" not in item["request"]:
            continue  # the problem asks for no point; nothing to grade
        problem = _shape_problem(part, answer[part], lang)
        if problem:
            notes.append(text(lang, "part_unreadable", part=text(lang, part), id=item["id"],
                              reason=problem))
            broken = True
            continue
        sent[part] = answer[part]
    return sent, notes, broken


def _is_entry(value):
    if isinstance(value, bool):
        return False
    if isinstance(value, int):
        return abs(value) <= 10 ** 15  # JSON numbers a double holds exactly
    return isinstance(value, str) or (isinstance(value, float) and math.isfinite(value))


def _shape_problem(part, value, lang):
    """Why a part cannot even be sent (not a list of entries), or None. Other shapes (3x3 where
    4x4 is asked) are sent: the service names them."""
    if not isinstance(value, list):
        return text(lang, "not_a_list", kind=kind_of(value, lang))
    rows = value if part == "matrix" else [value]
    if len(rows) > MAX_SIDE or any(not isinstance(r, list) or len(r) > MAX_SIDE for r in rows):
        return text(lang, "rows_not_lists" if part == "matrix" else "not_a_list",
                    kind=kind_of(value, lang), side=MAX_SIDE)
    for i, row in enumerate(rows):
        for j, entry in enumerate(row):
            if not _is_entry(entry):
                where = (f"/answer/matrix/{i}/{j}" if part == "matrix" else f"/answer/point/{j}")
                too_large = isinstance(entry, (int, float)) and not isinstance(entry, bool)
                return text(lang, "entry_too_large" if too_large else "entry_kind",
                            where=describe_pointer(where, lang), kind=kind_of(entry, lang))
    return None


def run_steps(client, steps):
    """Runs the requests a grading generator yields, one at a time; returns its result."""
    try:
        request = next(steps)
        while True:
            request = steps.send(client.call(*request))
    except StopIteration as done:
        return done.value


def run_all_steps(client, all_steps):
    """Runs several grading generators together: the requests they yield at the same time go
    to the service as one batch (client.call_many: pipelined on one connection), round after
    round. Returns their results in order."""
    results = [None] * len(all_steps)
    pending = {}
    for i, steps in enumerate(all_steps):
        try:
            pending[i] = next(steps)
        except StopIteration as done:
            results[i] = done.value
    call_many = getattr(client, "call_many", None)
    while pending:
        order = sorted(pending)
        answers = (call_many([pending[i] for i in order]) if call_many and len(order) > 1
                   else [client.call(*pending[i]) for i in order])
        pending = {}
        for i, answer in zip(order, answers):
            try:
                pending[i] = all_steps[i].send(answer)
            except StopIteration as done:
                results[i] = done.value
    return results


def grade_problem(client, assignment, item, answers, answers_error, lang):
    """One problem's test (its POST /v1/check requests one after another)."""
    return run_steps(client, problem_steps(assignment, item, answers, answers_error, lang))


def problem_steps(assignment, item, answers, answers_error, lang):
    """A generator: yields each (method, path, body) it needs, is sent (status, answer) back,
    and returns the problem's test."""
    points = float(item.get("points", 1))
    name = item.get("text_ru" if lang == "ru" else "text_en") or item.get("text_en", "")
    sent, notes, broken = _answer_for(item, answers, answers_error, lang)
    if sent is None:
        code = "unreadable" if answers_error or item["id"] in answers else "missing"
        lost = [{"code": code, "points": points, "message": notes[-1]}]
        return test_result("problem", item["id"], name, points, 0.0, notes, [code], lost,
                           lang=lang)
    body = {"problem": item["request"], "answer": sent,
            "tolerance": float(assignment.get("tolerance", 1e-3))}
    if lang != "en":  # the service's default
        body["lang"] = lang
    if item.get("credit"):
        body["credit"] = item["credit"]
    unreadable = []
    for _ in range(3):
        status, result = yield ("POST", "/v1/check", body)
        blamed = _blamed_parts(status, result)
        if not blamed or not set(blamed) <= set(body["answer"]):
            break
        # A part the service cannot read is shown to the student and graded as missing, so
        # the other part is still graded.
        for part, errors in blamed.items():
            unreadable.append(text(lang, "unreadable_part", part=text(lang, part),
                                   id=item["id"]))
            for pointer, message in errors:
                wrote = resolve_pointer(body, pointer)
                unreadable.append(text(lang, "unreadable_entry",
                                       where=describe_pointer(pointer, lang),
                                       wrote=json.dumps(wrote, ensure_ascii=False), message=message))
            body = dict(body, answer={k: v for k, v in body["answer"].items() if k != part})
    if status != 200 or not isinstance(result, dict):
        raise AssignmentError(f"POST /v1/check for problem {item['id']} answered {status}",
                              service_errors(result, f"(problem {item['id']})"))
    graded = _problem_feedback(item, name, points, result, notes + unreadable, lang)
    if unreadable or broken:
        graded["codes"].insert(0, "unreadable")
    return graded


def _blamed_parts(status, result):
    """{"matrix": [(pointer, message)], ...} when a 422 names only entries of the answer."""
    if status != 422 or not isinstance(result, dict):
        return {}
    parts = {}
    for error in result.get("errors") or []:
        pointer = str(error.get("pointer", ""))
        segments = pointer.strip("/").split("/")
        if len(segments) < 2 or segments[0] != "answer" or segments[1] not in ("matrix", "point"):
            return {}
        parts.setdefault(segments[1], []).append((pointer, str(error.get("message", ""))))
    return parts


def _problem_feedback(item, name, points, result, notes, lang):
    score = float(result.get("score", 0.0)) * points
    codes = [d.get("code", "") for d in result.get("diagnosis") or []]
    if result.get("correct"):
        return test_result("problem", item["id"], name, points, points,
                           notes + [text(lang, "correct")], lang=lang)
    lines = list(notes) + [text(lang, "not_correct")]
    for diagnosis in result.get("diagnosis") or []:
        lines.append("- " + str(diagnosis.get("message", diagnosis.get("code", ""))))
    credit = result.get("credit") or {}
    lost = []
    if credit.get("lost"):
        lines.append(text(lang, "lost"))
        for entry in credit["lost"]:
            amount = float(entry.get("points", 0.0)) * points
            lost.append({"code": entry.get("code"), "points": round(amount, 4),
                         "message": entry.get("message", "")})
            if amount > 0:
                lines.append(text(lang, "lost_line", points="-" + fmt(amount, 2),
                                  message=entry.get("message", "")))
            else:  # named without costing anything (e.g. a wrong fixed row)
                lines.append("- " + str(entry.get("message", "")))
    wrong = result.get("entries_wrong") or []
    if wrong:
        lines.append(text(lang, "entries"))
        for entry in wrong[:8]:
            expected = entry.get("expected_exact") or fmt(entry.get("expected"))
            if entry.get("expected_exact") and isinstance(entry.get("expected"), (int, float)):
                if entry["expected_exact"] != fmt(entry["expected"]):
                    expected = f"{entry['expected_exact']} = {fmt(entry['expected'])}"
            lines.append(text(lang, "entry", where=describe_pointer(entry.get("pointer", ""), lang),
                              expected=expected, got=fmt(entry.get("got"))))
        if len(wrong) > 8:
            lines.append(text(lang, "more_entries", n=len(wrong) - 8))
    return test_result("problem", item["id"], name, points, score, lines, codes, lost, lang=lang)


# ---- Images ---------------------------------------------------------------------------------


def grade_scene(client, scene, student_dir, lang):
    """One image's test (one POST /v1/compare)."""
    return run_steps(client, scene_steps(scene, student_dir, lang))


def scene_steps(scene, student_dir, lang):
    """A generator like problem_steps, for one image."""
    points = float(scene.get("points", 1))
    name = scene.get("name_ru" if lang == "ru" else "name") or scene.get("name") or scene["file"]
    path = os.path.join(student_dir, scene["file"])
    try:
        with open(path, "rb") as f:
            png = f.read()
    except OSError:
        return test_result("scene", scene["id"], name, points, 0.0,
                           [text(lang, "no_image", file=scene["file"])], ["missing"], lang=lang)
    options = {k: scene[k] for k in COMPARE_OPTIONS if k in scene}
    candidate = base64.b64encode(png).decode("ascii")

    body = {"kind": scene["kind"], "request": scene["request"], "candidate_png_base64": candidate,
            "lang": lang, "diff_png": "if_failed"}
    body.update(options)
    listed = {m["code"]: m for m in scene.get("mistakes") or []}
    if listed:
        # The service compares a failed image with the reference of each mistaken request and
        # explains the first it matches: with the assignment's own message in the feedback's
        # language, else its default one for the code, with the figures of this image.
        body["mistakes"] = [{"code": m["code"], "request_patch": m["request_patch"],
                             **({"message": m[key]} if m.get(key) else {})}
                            for m in listed.values()
                            for key in ("message_ru" if lang == "ru" else "message",)]
    status, result = yield ("POST", "/v1/compare", body)
    if status in (413, 422) and isinstance(result, dict) and all(
            str(e.get("pointer", "")).startswith("/candidate_png_base64")
            for e in result.get("errors") or [{"pointer": ""}]):
        lines = [text(lang, "image_unreadable", file=scene["file"])]
        for error in result.get("errors") or [{"message": result.get("detail", "")}]:
            lines.append("  - " + str(error.get("message", "")))
        lost = [{"code": "unreadable", "points": points, "message": lines[-1].strip()[2:]}]
        return test_result("scene", scene["id"], name, points, 0.0, lines, ["unreadable"], lost,
                           lang=lang)
    if status != 200 or not isinstance(result, dict):
        raise AssignmentError(f"POST /v1/compare for scene {scene['id']} answered {status}",
                              service_errors(result, f"(scene {scene['id']})"))
    if result.get("pass"):
        return test_result("scene", scene["id"], name, points, points, [text(
            lang, "image_pass", max_error=fmt(result.get("max_error")),
            percent=fmt(result.get("percent_failed"), 2))], lang=lang)

    lines = [text(lang, "image_fail", percent=fmt(result.get("percent_failed"), 2),
                  threshold=fmt(result.get("threshold", options.get("threshold", 0.02))),
                  allowed=fmt(result.get("fail_percent", options.get("fail_percent", 0.5))))]
    where = result.get("max_error_pixel")
    if where:
        lines.append(text(lang, "image_worst", max_error=fmt(result.get("max_error")),
                          x=where[0], y=where[1]))
    diff = result.get("diff_png_base64")
    diff_png = base64.b64decode(diff) if diff else None
    if diff_png:
        lines.append(text(lang, "image_diff", name=f"{scene['id']}_diff.png"))

    # Which listed mistake explains it (the service's diagnosis).
    score, codes, lost = 0.0, [], []
    matched = result.get("mistake")
    if isinstance(matched, dict) and matched.get("code") in listed:
        mistake = listed[matched["code"]]
        score = float(mistake.get("credit", 0.0)) * points
        codes.append(mistake["code"])
        lost.append({"code": mistake["code"], "points": round(points - score, 4),
                     "message": str(matched.get("message") or mistake["code"])})
    if not codes:
        if scene.get("mistakes"):
            lines.append(text(lang, "image_no_mistake"))
        lost.append({"code": "image_mismatch", "points": points,
                     "message": text(lang, "image_mismatch")})
    lines.append(text(lang, "lost"))
    for entry in lost:
        lines.append(text(lang, "lost_line", points="-" + fmt(entry["points"], 2),
                          message=entry["message"]))
    return test_result("scene", scene["id"], name, points, score, lines, codes, lost, diff_png,
                       lang=lang)


# ---- A student ------------------------------------------------------------------------------


def _not_json_constant(name):
    raise ValueError(f"{name} is not a number JSON allows")


def load_answers(student_dir, lang):
    """(answers, None) or ({}, the reason no answer can be read)."""
    path = os.path.join(student_dir, ANSWERS_FILE)
    try:
        with open(path, "rb") as f:
            raw = f.read(MAX_ANSWERS_BYTES + 1)
    except FileNotFoundError:
        return {}, text(lang, "no_answers_file")
    except OSError as error:
        return {}, text(lang, "answers_not_json", error=error.strerror or str(error))
    try:
        if len(raw) > MAX_ANSWERS_BYTES:
            raise ValueError(f"larger than {MAX_ANSWERS_BYTES} bytes")
        answers = json.loads(raw.decode("utf-8"), parse_constant=_not_json_constant)
    except UnicodeDecodeError:
        return {}, text(lang, "answers_not_json", error="not UTF-8")
    except json.JSONDecodeError as error:
        return {}, text(lang, "answers_not_json",
                        error=f"{error.msg}, line {error.lineno}, column {error.colno}")
    except (ValueError, RecursionError) as error:
        return {}, text(lang, "answers_not_json", error=str(error) or "too deeply nested")
    if not isinstance(answers, dict):
        return {}, text(lang, "answers_not_object", kind=kind_of(answers, lang))
    return answers, None


def grade_student(client, assignment, problems, student_dir, lang, answers=None):
    """Every test of one student. `answers` may be given directly (a platform's form fields);
    otherwise answers.json is read from the student's folder."""
    if answers is None:
        answers, answers_error = load_answers(student_dir, lang)
    else:
        answers_error = None
    # Every problem's and image's first request goes out together (pipelined).
    tests = run_all_steps(
        client, [problem_steps(assignment, item, answers, answers_error, lang)
                 for item in problems] +
        [scene_steps(scene, student_dir, lang) for scene in assignment.get("scenes") or []])
    score = round(sum(t["score"] for t in tests), 4)
    max_score = round(sum(t["max_score"] for t in tests), 4)
    summary = text(lang, "summary", score=fmt(score, 2), max_score=fmt(max_score, 2))
    failed = [t for t in tests if not t["passed"]]
    if failed:
        summary += text(lang, "summary_lost", names=", ".join(t["name"].split(":")[0]
                                                               for t in failed))
    return {"score": score, "max_score": max_score, "output": summary, "tests": tests}
