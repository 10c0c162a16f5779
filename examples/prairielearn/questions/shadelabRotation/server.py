"""PrairieLearn question server for shadelab: generate() gets the variant's problems from the
service (GET /v1/problems/rotation with the seed derived from PrairieLearn's variant seed and
the filters of tests/assignment.json); the external grader (serverFilesCourse/shadelab_grader)
grades the submitted answers.json and images. grade() grades answers.json with POST /v1/check
itself when externalGradingOptions.enabled is false (PrairieLearn does not call it for an
externally graded question). The service URL is serverFilesCourse/shadelab_grader/config.json's
"url" (SHADELAB_URL overrides it)."""

import base64
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def _grader_dir(data):
    course = (data.get("options") or {}).get("server_files_course_path") or \
        os.path.join(HERE, "..", "..", "serverFilesCourse")
    return os.path.join(course, "shadelab_grader")


def _setup(data):
    grader = _grader_dir(data)
    if grader not in sys.path:
        sys.path.insert(0, grader)
    from grading import core, service, texts  # noqa: E402  (the course's copy)
    assignment, errors = core.load_assignment(os.path.join(HERE, "tests", "assignment.json"))
    if errors:
        raise ValueError("tests/assignment.json is not valid: " +
                         "; ".join(f"{p}: {r}" for p, r in errors[:5]))
    with open(os.path.join(grader, "config.json"), encoding="utf-8") as f:
        config = json.load(f)
    url = os.environ.get("SHADELAB_URL") or config["url"]
    client = service.Client(url, retries=int(config.get("retries", 3)),
                            timeout=float(config.get("timeout", 20)), max_wait=5.0)
    return core, texts, assignment, client


def generate(data):
    core, texts, assignment, client = _setup(data)
    lang = assignment.get("lang", "en")
    shared = core.shared_problems(client, assignment)
    # PrairieLearn's variant seed stands for the student: the same derivation as grade.py's.
    problems, seed = core.student_problems(client, assignment, shared,
                                           str(data.get("variant_seed", 0)))
    from grading import sheets  # noqa: E402
    data["params"]["shadelab"] = {
        "lang": lang,
        "seed": None if seed is None else str(seed),
        "intro": texts.text(lang, "sheet_intro"),
        "problems": [dict(p, text=p.get("text_ru" if lang == "ru" else "text_en", ""),
                          latex=sheets.problem_formula(p["request"], lang)) for p in problems],
        "scenes": [{"file": s["file"], "name": s.get("name_ru" if lang == "ru" else "name", "")}
                   for s in assignment.get("scenes") or []],
        "files": ",".join(s["file"] for s in assignment.get("scenes") or []),
        "answers_template": json.dumps(
            {p["id"]: {"matrix": [["", "", "", ""] for _ in range(4)],
                       **({"point": ["", "", ""]} if "point" in p["request"] else {})}
             for p in problems}, indent=2),
    }
    data["correct_answers"]["answers.json"] = None


def _submitted_answers(data):
    for f in (data.get("submitted_answers") or {}).get("_files") or []:
        if f.get("name") == "answers.json":
            return base64.b64decode(f.get("contents", "")).decode("utf-8", "replace")
    return None


def parse(data):
    raw = _submitted_answers(data)
    if raw is None:
        return
    try:
        answers = json.loads(raw)
    except ValueError as error:
        data["format_errors"]["answers.json"] = f"answers.json is not valid JSON: {error}"
        return
    if not isinstance(answers, dict):
        data["format_errors"]["answers.json"] = "answers.json must hold an object"


def grade(data):
    core, texts, assignment, client = _setup(data)
    shadelab = data["params"]["shadelab"]
    lang = shadelab.get("lang", "en")
    raw = _submitted_answers(data)
    if raw is None:
        data["format_errors"]["answers.json"] = texts.text(lang, "no_answers_file")
        return
    answers = json.loads(raw)
    total = points = 0.0
    feedback = []
    for item in shadelab["problems"]:
        t = core.grade_problem(client, assignment, item, answers, None, lang)
        if "unreadable" in t["codes"]:
            data["format_errors"][item["id"]] = t["output"]
            continue
        data["partial_scores"][item["id"]] = {
            "score": t["score"] / t["max_score"], "weight": t["max_score"],
            "feedback": t["output"]}
        total += t["score"]
        points += t["max_score"]
        feedback.append(f"{t['name']}\n{t['output']}")
    if data["format_errors"]:
        return
    data["score"] = total / points if points else 0.0
    data["feedback"]["shadelab"] = "\n\n".join(feedback)
