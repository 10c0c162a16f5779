#!/usr/bin/env python3
"""Makes a large class for the grading benchmark (bench/grade/run.sh): N students of an
assignment with a variant per student (examples/assignment_variants.json), each with
answers.json for their own variant and the assignment's images, the sample mistakes mixed in.

    python3 bench/grade/make_class.py --url http://127.0.0.1:8080 --shadelab build/ci/server/shadelab \
        --assignment examples/assignment_variants.json --students 10000 --out /tmp/class

Answers come from an independent reference (tests/grade/reference.py), not from the service.
Mix, by student number: 1 in 10 has v2 transposed, 1 in 10 v1 with the angle's sign flipped,
1 in 20 leaves v1's point out, 1 in 20 writes v1 in notation ("cos(60deg)"); 3 in 20 render the
sphere with Gouraud and 1 in 20 with flat shading, 1 in 20 submits no fill. Every PNG has one
pixel changed by 1/255 (within tolerance), so no two students' files are the same bytes."""

import argparse
import hashlib
import json
import os
import struct
import subprocess
import sys
import tempfile
import urllib.parse
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tests", "grade"))
sys.path.insert(0, os.path.join(HERE, "..", "..", "examples"))
import reference  # noqa: E402
from grading.service import Client  # noqa: E402
from server_helper import read_png  # noqa: E402,F401  (the tests' PNG reader; class_run uses it too)


def write_png(width, height, rows):
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + \
            struct.pack(">I", zlib.crc32(kind + body))
    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    return (b"\x89PNG\r\n\x1a\n" +
            chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw, 1)) + chunk(b"IEND", b""))


def nudged(png, k):
    """The image with one pixel (chosen by k) changed by 1/255 in its red channel."""
    width, height, rows = png
    x, y = k % width, (k // width) % height
    rows = [bytearray(r) for r in rows]
    rows[y][3 * x] = rows[y][3 * x] + 1 if rows[y][3 * x] < 255 else 254
    return write_png(width, height, rows)


def student_seed(salt, student):
    return int(hashlib.sha256((salt + "\n" + student).encode()).hexdigest()[:16], 16)


def notation(request):
    """An x-axis rotation's answer written as students do: cos/sin of degrees."""
    a = request["rotation"]["angle_deg"]
    out = reference.answer(request)
    out["matrix"] = [[1, 0, 0, 0], [0, f"cos({a}deg)", f"-sin({a}deg)", 0],
                     [0, f"sin({a}deg)", f"cos({a}deg)", 0], [0, 0, 0, 1]]
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--url", required=True)
    parser.add_argument("--shadelab", required=True)
    parser.add_argument("--assignment", required=True)
    parser.add_argument("--students", type=int, default=10000)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    with open(args.assignment, encoding="utf-8") as f:
        assignment = json.load(f)
    # A variant per student (variants), or the same seeded set for all (problem_set).
    variants = assignment.get("variants") or {"salt": None, "id_prefix": None,
                                              **assignment["problem_set"]}
    filters = variants.get("filters") or {}
    query = {}
    if "counts" in filters:
        query["kinds"] = ",".join(f"{k}:{n}" for k, n in filters["counts"].items())
    if "angles_deg" in filters:
        query["angles"] = ",".join(str(a) for a in filters["angles_deg"])
    if "count" in variants:
        query["count"] = variants["count"]
    sphere, fill = assignment["scenes"]
    images = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, scene, patch in (("perfect", sphere, {}), ("gouraud", sphere, {"shading": "gouraud"}),
                                   ("flat", sphere, {"shading": "flat"}), ("fill", fill, {})):
            path = os.path.join(tmp, name + ".json")
            with open(path, "w") as f:
                json.dump(dict(scene["request"], **patch), f)
            subprocess.run([args.shadelab, scene["kind"], path, "-o", path + ".png"], check=True)
            with open(path + ".png", "rb") as f:
                images[name] = read_png(f.read())
    os.makedirs(args.out, exist_ok=True)
    client = Client(args.url)
    for i in range(args.students):
        student = f"s{i:05d}"
        seed = student_seed(variants["salt"], student) if variants["salt"] else variants["seed"]
        status, result = client.call(
            "GET", "/v1/problems/rotation?" + urllib.parse.urlencode(dict(query, seed=seed)))
        if status != 200:
            raise SystemExit(f"make_class.py: GET /v1/problems/rotation answered {status}: {result}")
        problems = result["problems"]
        ids = [f"{variants.get('id_prefix') or 'v'}{k}" if variants["salt"] else p["id"]
               for k, p in enumerate(problems, 1)]
        answers = {i: reference.answer(p["request"]) for i, p in zip(ids, problems)}
        v1, v2 = ids[0], ids[1]
        if i % 10 == 1:
            answers[v2] = reference.answer(problems[1]["request"], ["transposed"])
        if i % 10 == 2:
            answers[v1] = reference.answer(problems[0]["request"], ["angle_sign"])
        if i % 20 == 3:
            del answers[v1]["point"]
        if i % 20 == 4 and problems[0]["request"]["rotation"]["axis"] == "x":
            answers[v1] = notation(problems[0]["request"])
        folder = os.path.join(args.out, student)
        os.makedirs(folder, exist_ok=True)
        with open(os.path.join(folder, "answers.json"), "w") as f:
            json.dump(answers, f)
        kind = "gouraud" if i % 20 in (5, 6, 7) else "flat" if i % 20 == 8 else "perfect"
        with open(os.path.join(folder, sphere["file"]), "wb") as f:
            f.write(nudged(images[kind], i))
        if i % 20 != 9:
            with open(os.path.join(folder, fill["file"]), "wb") as f:
                f.write(nudged(images["fill"], i))
    print(f"make_class.py: {args.students} students in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
