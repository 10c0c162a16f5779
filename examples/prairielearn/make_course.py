#!/usr/bin/env python3
"""Assembles the PrairieLearn course template with the grading package inside:

    python3 examples/prairielearn/make_course.py --url https://shadelab.example.org --out COURSE

COURSE/questions/shadelabRotation/ is the question (info.json, question.html, server.py,
tests/assignment.json); COURSE/serverFilesCourse/shadelab_grader/ the external grader (run.sh,
config.json with --url, and a copy of examples/grading/)."""

import argparse
import json
import os
import shutil
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE = os.path.join(HERE, "..", "grading")


def build(out, url, lang=None):
    if os.path.exists(out) and os.listdir(out):
        raise SystemExit(f"make_course.py: {out} exists and is not empty")
    shutil.copytree(HERE, out, dirs_exist_ok=True,
                    ignore=shutil.ignore_patterns("make_course.py", "README.md", "__pycache__"))
    target = os.path.join(out, "serverFilesCourse", "shadelab_grader", "grading")
    shutil.copytree(PACKAGE, target, ignore=shutil.ignore_patterns("__pycache__"))
    config_path = os.path.join(out, "serverFilesCourse", "shadelab_grader", "config.json")
    with open(config_path, encoding="utf-8") as f:
        config = json.load(f)
    config["url"] = url
    if lang:
        config["lang"] = lang
    with open(config_path, "w", encoding="utf-8") as f:
        json.dump(config, f, indent=2)
        f.write("\n")


def main():
    parser = argparse.ArgumentParser(description="Assemble the PrairieLearn course template.")
    parser.add_argument("--url", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--lang", choices=("en", "ru"))
    args = parser.parse_args()
    build(args.out, args.url, args.lang)
    print(f"make_course.py: wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
