"""PrairieLearn external grader: grade a submission with the shadelab service.

    python3 -m grading.prairielearn [--root /grade]

Reads <root>/data/data.json (the question's data: params.shadelab.problems, the variant that
server.py's generate() got from the service), the student's files under <root>/student
(answers.json and the PNGs the assignment lists), the question's assignment in
<root>/tests/assignment.json, and the service URL from config.json beside this package
(<root>/serverFilesCourse/shadelab_grader/config.json; SHADELAB_URL overrides it). Writes
<root>/results/results.json: score 0..1, message, tests with points, max_points, message and,
for an image that failed, its diff image in `images` as a data URI. A submission that cannot be
read (answers.json missing or not JSON, an entry or an image that cannot be read) or a service
that cannot be reached gives "gradable": false with the reason, so the student loses no
attempt."""

import argparse
import json
import os
import sys

from . import core, formats
from .service import Client, ServiceError

HERE = os.path.dirname(os.path.abspath(__file__))


def read_config(root):
    candidates = [os.path.join(HERE, "..", "config.json"),
                  os.path.join(root, "serverFilesCourse", "shadelab_grader", "config.json")]
    config = {}
    for path in candidates:
        if os.path.exists(path):
            with open(path, encoding="utf-8") as f:
                config = json.load(f)
            break
    if os.environ.get("SHADELAB_URL"):
        config["url"] = os.environ["SHADELAB_URL"]
    return config


def problems_from_params(data):
    shadelab = (data.get("params") or {}).get("shadelab") or {}
    return shadelab.get("problems") or [], shadelab.get("lang")


def grade(root):
    """The results.json document for the job under `root`."""
    with open(os.path.join(root, "data", "data.json"), encoding="utf-8") as f:
        data = json.load(f)
    assignment, errors = core.load_assignment(os.path.join(root, "tests", "assignment.json"))
    if errors:
        detail = "; ".join(f"{p or '(file)'}: {r}" for p, r in errors[:5])
        raise core.AssignmentError(f"the question's tests/assignment.json is not valid: {detail}")
    config = read_config(root)
    if not config.get("url"):
        raise core.AssignmentError("no service URL in shadelab_grader/config.json "
                                   "(or SHADELAB_URL)")
    problems, lang = problems_from_params(data)
    lang = lang or config.get("lang") or assignment.get("lang", "en")
    client = Client(config["url"], retries=int(config.get("retries", 3)),
                    timeout=float(config.get("timeout", 20)), max_wait=5.0)
    if not problems:
        problems = core.shared_problems(client, assignment)
    student_dir = os.path.join(root, "student")
    graded = core.grade_student(client, assignment, problems, student_dir, lang)
    unreadable = [t for t in graded["tests"] if "unreadable" in t["codes"]]
    if unreadable:
        message = "\n\n".join(t["output"] for t in unreadable)
        return formats.prairielearn_results(graded, gradable=False, message=message)
    return formats.prairielearn_results(graded)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", default=os.environ.get("GRADE_ROOT", "/grade"))
    args = parser.parse_args(argv)
    status = 0
    try:
        results = grade(args.root)
    except ServiceError as error:
        results = {"gradable": False, "message": f"The grading service is not available "
                   f"right now ({error}). This submission costs no attempt: submit it again "
                   f"later.", "tests": []}
        status = 2
    except (core.AssignmentError, OSError, ValueError) as error:
        results = {"gradable": False, "message": f"This question cannot be graded: {error}. "
                   f"Please tell the course staff; this submission costs no attempt.",
                   "tests": []}
        status = 3
    os.makedirs(os.path.join(args.root, "results"), exist_ok=True)
    formats.write_json(os.path.join(args.root, "results", "results.json"), results, indent=2)
    print(results.get("message", ""))
    return status


if __name__ == "__main__":
    sys.exit(main())
