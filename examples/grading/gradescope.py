"""Gradescope autograder: grade the submission in <root>/submission with the shadelab service
and write <root>/results/results.json (Gradescope's autograder specifications).

    python3 -m grading.gradescope [--root /autograder]

<root>/source holds the bundle: config.json ({"url": the service, "lang": "en"|"ru",
"student_id": "email"|"id"|"sid"|"name", "timeout": seconds}; the environment variables
SHADELAB_URL and SHADELAB_LANG override it), assignment.json and this package. The student id
of a variant comes from <root>/submission_metadata.json (users[0], the field config.student_id,
default email). Exit status 0 when results.json is written (whatever the score); 2 when the
service cannot be reached (no results.json is written, so Gradescope reports the autograder as
failed and the student loses nothing; the reason is on stdout for the staff); 3 when the
bundle's assignment or configuration is not valid (also no results.json)."""

import argparse
import json
import os
import sys
import time

from . import core, formats
from .service import Client, ServiceError


def read_config(source):
    path = os.path.join(source, "config.json")
    try:
        with open(path, encoding="utf-8") as f:
            config = json.load(f)
    except FileNotFoundError:
        config = {}
    except (OSError, ValueError) as error:
        raise core.AssignmentError(f"{path} cannot be read: {error}")
    if not isinstance(config, dict):
        raise core.AssignmentError(f"{path} must hold an object")
    unknown = sorted(set(config) - {"url", "lang", "student_id", "timeout", "retries"})
    if unknown:
        raise core.AssignmentError(f"{path}: unknown keys {', '.join(unknown)} (allowed: url, "
                                   f"lang, student_id, timeout, retries)")
    config = dict(config)
    config["url"] = os.environ.get("SHADELAB_URL") or config.get("url")
    config["lang"] = os.environ.get("SHADELAB_LANG") or config.get("lang")
    if not config["url"]:
        raise core.AssignmentError(f"{path}: no service URL (\"url\", or SHADELAB_URL)")
    if config["lang"] not in (None, "en", "ru"):
        raise core.AssignmentError(f"{path}: lang must be en or ru")
    if config.get("student_id", "email") not in ("email", "id", "sid", "name"):
        raise core.AssignmentError(f"{path}: student_id must be email, id, sid or name")
    return config


def student_id(root, field):
    """The submitter's id from submission_metadata.json, or None."""
    try:
        with open(os.path.join(root, "submission_metadata.json"), encoding="utf-8") as f:
            users = json.load(f).get("users") or []
        value = users[0].get(field) if users else None
    except (OSError, ValueError, AttributeError):
        return None
    return None if value in (None, "") else str(value)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", default=os.environ.get("AUTOGRADER_ROOT", "/autograder"))
    args = parser.parse_args(argv)
    started = time.monotonic()
    source = os.path.join(args.root, "source")
    results_dir = os.path.join(args.root, "results")
    try:
        config = read_config(source)
        assignment, errors = core.load_assignment(os.path.join(source, "assignment.json"))
        if errors:
            raise core.AssignmentError("assignment.json is not valid", errors)
        lang = config.get("lang") or assignment.get("lang", "en")
        client = Client(config["url"], retries=int(config.get("retries", 5)),
                        timeout=float(config.get("timeout", 60)),
                        log=lambda m: print(m, flush=True))
        shared = core.shared_problems(client, assignment)
        student = None
        if assignment.get("variants"):
            student = student_id(args.root, config.get("student_id", "email"))
            if student is None:
                raise core.AssignmentError("the assignment has a variant per student, but "
                                           "submission_metadata.json names no submitter")
        problems, seed = core.student_problems(client, assignment, shared, student or "")
        graded = core.grade_student(client, assignment, problems,
                                    os.path.join(args.root, "submission"), lang)
    except ServiceError as error:
        print(f"run_autograder: {error}", flush=True)
        return 2
    except core.AssignmentError as error:
        print(f"run_autograder: {error}", flush=True)
        for pointer, reason in error.errors:
            print(f"  {pointer}: {reason}", flush=True)
        return 3
    # Gradescope shows no image field: the diff images are described in the text and kept
    # beside results.json for the staff.
    os.makedirs(results_dir, exist_ok=True)
    for t in graded["tests"]:
        if t.get("diff_png"):
            with open(os.path.join(results_dir, f"{t['id']}_diff.png"), "wb") as f:
                f.write(t["diff_png"])
    extra = {"student": student} if student else {}
    if seed is not None:
        extra["seed"] = str(seed)
    results = formats.gradescope_results(graded, time.monotonic() - started, extra or None)
    formats.write_json(os.path.join(results_dir, "results.json"), results, indent=2)
    print(f"run_autograder: {graded['output']}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
