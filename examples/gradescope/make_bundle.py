#!/usr/bin/env python3
"""Builds the Gradescope autograder zip (setup.sh, run_autograder, config.json, assignment.json
and the grading package at the root of the archive):

    python3 examples/gradescope/make_bundle.py --assignment examples/assignment.json \
        --url https://shadelab.example.org --out autograder.zip [--lang ru] [--dir FOLDER]

--dir writes the same files into a folder instead (laid out as /autograder/source)."""

import argparse
import json
import os
import stat
import sys
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE = os.path.join(HERE, "..", "grading")
sys.path.insert(0, os.path.join(HERE, ".."))

from grading import core  # noqa: E402


def files(assignment_path, config):
    """(name in the bundle, bytes, executable) for every file."""
    out = []
    for name in ("setup.sh", "run_autograder"):
        with open(os.path.join(HERE, name), "rb") as f:
            out.append((name, f.read(), True))
    out.append(("config.json", (json.dumps(config, indent=2) + "\n").encode(), False))
    with open(assignment_path, "rb") as f:
        out.append(("assignment.json", f.read(), False))
    for name in sorted(os.listdir(PACKAGE)):
        if name.endswith((".py", ".json")):
            with open(os.path.join(PACKAGE, name), "rb") as f:
                out.append((f"grading/{name}", f.read(), False))
    return out


def main():
    parser = argparse.ArgumentParser(description="Build the Gradescope autograder bundle.")
    parser.add_argument("--assignment", required=True)
    parser.add_argument("--url", required=True, help="the shadelab service the autograder calls")
    parser.add_argument("--lang", choices=("en", "ru"))
    parser.add_argument("--student-id", default="email", choices=("email", "id", "sid", "name"))
    parser.add_argument("--out", help="the zip to write")
    parser.add_argument("--dir", help="write the files into this folder instead")
    args = parser.parse_args()
    if bool(args.out) == bool(args.dir):
        parser.error("give exactly one of --out and --dir")
    _, errors = core.load_assignment(args.assignment)
    if errors:
        for pointer, reason in errors:
            print(f"make_bundle.py: {args.assignment}: {pointer}: {reason}", file=sys.stderr)
        return 3
    config = {"url": args.url, "student_id": args.student_id, "timeout": 60}
    if args.lang:
        config["lang"] = args.lang
    entries = files(args.assignment, config)
    if args.dir:
        for name, data, executable in entries:
            path = os.path.join(args.dir, name)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "wb") as f:
                f.write(data)
            if executable:
                os.chmod(path, 0o755)
        return 0
    with zipfile.ZipFile(args.out, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data, executable in entries:
            info = zipfile.ZipInfo(name, date_time=(2026, 1, 1, 0, 0, 0))
            info.external_attr = ((0o755 if executable else 0o644) | stat.S_IFREG) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, data)
    print(f"make_bundle.py: wrote {args.out} ({len(entries)} files)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
