#!/usr/bin/env python3
"""Regenerates the sample students' PNGs with the offline CLI (`shadelab render|fill REQ.json -o
OUT.png`) from the scenes of examples/assignment.json:

    python3 examples/submissions/make_images.py build/ci/server/shadelab [STUDENT...]

perfect/           every scene exactly as asked;
typical_mistakes/  the sphere shaded with Gouraud instead of Phong, the fill as asked;
careless/          the sphere in flat shading, no fill.
"""

import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))

# What each sample student changed in a scene's request (a JSON merge patch on the top level).
STUDENTS = {
    "perfect": {},
    "typical_mistakes": {"phong_sphere": {"shading": "gouraud"}},
    "careless": {"phong_sphere": {"shading": "flat"}, "seed_fill": None},
}


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 1
    shadelab = sys.argv[1]
    wanted = set(sys.argv[2:]) or set(STUDENTS)
    with open(os.path.join(HERE, "..", "assignment.json"), encoding="utf-8") as f:
        assignment = json.load(f)
    with tempfile.TemporaryDirectory() as tmp:
        for student, changes in STUDENTS.items():
            if student not in wanted:
                continue
            for scene in assignment["scenes"]:
                if scene["id"] in changes and changes[scene["id"]] is None:
                    continue  # this student submits no such image
                request = dict(scene["request"])
                request.update(changes.get(scene["id"], {}))
                path = os.path.join(tmp, f"{student}_{scene['id']}.json")
                with open(path, "w", encoding="utf-8") as f:
                    json.dump(request, f)
                out = os.path.join(HERE, student, scene["file"])
                subprocess.run([shadelab, scene["kind"], path, "-o", out], check=True)
                print(f"wrote {os.path.relpath(out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
