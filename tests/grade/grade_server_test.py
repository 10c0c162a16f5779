#!/usr/bin/env python3
"""End to end: start the real service (`shadelab serve --port 0`), make a class, grade it with
examples/grade.py in English and in Russian, and check the grades and feedback a course would
hand out.

    python3 grade_server_test.py --shadelab build/ci/server/shadelab --source .

The class is built here from the sample assignment (examples/assignment.json: problems 1.1-1.3
of the lecture, a Phong sphere and a seed fill) with answers computed by an independent reference
(reference.py): perfect work, the same in students' notation, each known mistake alone and in
pairs, missing parts, wrong shapes, unreadable entries and files, and the image mistakes the
assignment lists. The expected grades follow from the assignment's policy alone: per_mistake
with transposed -50 %, angle_sign -50 %, radians_for_degrees -50 %, translation_order -25 % (of
2 points; translation_misplaced and through_point_ignored at the service's default -50 %), a
missing part costing its share of the 15 entries; 1.3 per_entry (the share of the
15 entries right); the sphere in Gouraud earns half, in flat shading a quarter.
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import reference  # noqa: E402
from server_helper import command_line, grading_server, load_json, tiny_png  # noqa: E402

ARGS = None  # the command line (server_helper.command_line), set in __main__


def per_entry_share(request, mistakes, tolerance=1e-3):
    """The share of the 12 + 3 informative entries a mistaken answer gets right."""
    right, wrong = reference.answer(request), reference.answer(request, mistakes)
    pairs = [(right["matrix"][i][j], wrong["matrix"][i][j]) for i in range(3) for j in range(4)]
    pairs += list(zip(right["point"], wrong["point"]))
    return sum(abs(a - b) <= tolerance for a, b in pairs) / len(pairs)


class ClassFixture:
    """The class: student -> (answers or raw text, {scene file: PNG bytes or None})."""

    def __init__(self, assignment, images):
        p = {item["id"]: item["request"] for item in assignment["problems"]}
        good = {pid: reference.answer(req) for pid, req in p.items()}
        self.students = {}
        self.expected = {}  # student -> {test id: score}

        def add(name, answers, expected, scene_images=("perfect", "perfect")):
            self.students[name] = (answers, scene_images)
            scores = {"1.1": 2, "1.2": 2, "1.3": 2, "phong_sphere": 2, "seed_fill": 2}
            scores.update(expected)
            self.expected[name] = scores

        def with_(**changes):
            answers = json.loads(json.dumps(good))
            for pid, value in changes.items():
                pid = pid[1:].replace("_", ".")  # p1_2 -> 1.2
                if value is None:
                    del answers[pid]
                else:
                    answers[pid] = value
            return answers

        add("perfect", with_(), {})
        notation = with_(p1_1={
            "matrix": [[1, 0, 0, 0], [0, "cos(pi/3)", "-sin(60deg)", 0],
                       [0, "sin(60°)", "1/2", 0], ["0", 0, 0, "1"]],
            "point": ["10", "-5*sqrt(3)", "5"]}, p1_2={
            "matrix": [[1, 0, 0, 0], [0, "1/2", "-sqrt(3)/2", "5/2 + 5*sqrt(3)/2"],
                       [0, "sqrt(3)/2", "0.5", "5/2 - 5*sqrt(3)/2"], [0, 0, 0, 1]],
            "point": [10, "5/2 - 5*sqrt(3)/2", "15/2 - 5*sqrt(3)/2"]})
        add("notation", notation, {})
        # One mistake at a time, on the problem where it can happen.
        add("angle_sign", with_(p1_1=reference.answer(p["1.1"], ["angle_sign"])), {"1.1": 1})
        add("radians", with_(p1_1=reference.answer(p["1.1"], ["radians_for_degrees"])),
            {"1.1": 1})
        add("transposed", with_(p1_2=reference.answer(p["1.2"], ["transposed"])), {"1.2": 1})
        add("translation_order", with_(p1_2=reference.answer(p["1.2"], ["translation_order"])),
            {"1.2": 1.5})
        add("translation_misplaced",
            with_(p1_2=reference.answer(p["1.2"], ["translation_misplaced"])), {"1.2": 1})
        add("through_point_ignored",
            with_(p1_2=reference.answer(p["1.2"], ["through_point_ignored"])), {"1.2": 1})
        share = per_entry_share(p["1.3"], ["axis_not_normalized"])
        add("axis_not_normalized",
            with_(p1_3=reference.answer(p["1.3"], ["axis_not_normalized"])),
            {"1.3": round(2 * share, 4)})
        # Two at once never score more than one of them alone.
        add("transposed_and_angle_sign",
            with_(p1_2=reference.answer(p["1.2"], ["transposed", "angle_sign"])), {"1.2": 0})
        add("through_point_ignored_and_radians",
            with_(p1_2=reference.answer(p["1.2"], ["through_point_ignored",
                                                    "radians_for_degrees"])), {"1.2": 0})
        add("transposed_and_translation_order",
            with_(p1_2=reference.answer(p["1.2"], ["transposed", "translation_order"])),
            {"1.2": 0.5})
        # Parts left out, wrong shapes, entries that cannot be read.
        add("no_point", with_(p1_1={"matrix": good["1.1"]["matrix"]}), {"1.1": 1.6})
        add("no_matrix", with_(p1_2={"point": good["1.2"]["point"]}), {"1.2": 0.4})
        add("no_answer", with_(p1_3=None), {"1.3": 0})
        block = [row[:3] for row in good["1.1"]["matrix"][:3]]
        add("three_by_three", with_(p1_1={"matrix": block, "point": good["1.1"]["point"]}),
            {"1.1": 0.4})
        typo = json.loads(json.dumps(good["1.1"]))
        typo["matrix"][1][2] = "-sqr(3)/2"
        add("typo", with_(p1_1=typo), {"1.1": 0.4})
        add("broken_json", '{"1.1": {"matrix": [[1, 0, 0, 0],', {"1.1": 0, "1.2": 0, "1.3": 0})
        add("not_an_object", "[1, 2, 3]", {"1.1": 0, "1.2": 0, "1.3": 0})
        # Images: the listed mistakes earn their credit; broken files earn nothing.
        add("gouraud", with_(), {"phong_sphere": 1}, ("gouraud", "perfect"))
        add("flat", with_(), {"phong_sphere": 0.5}, ("flat", "perfect"))
        add("bad_images", with_(), {"phong_sphere": 0, "seed_fill": 0}, ("small", "jpeg"))
        add("no_images", with_(), {"phong_sphere": 0, "seed_fill": 0}, (None, None))
        self.images = images

    def write(self, root):
        for name, (answers, (sphere, fill)) in self.students.items():
            folder = os.path.join(root, name)
            os.makedirs(folder)
            with open(os.path.join(folder, "answers.json"), "w", encoding="utf-8") as f:
                f.write(answers if isinstance(answers, str) else json.dumps(answers))
            for file, kind in (("phong_sphere.png", sphere), ("seed_fill.png", fill)):
                if kind is not None:
                    with open(os.path.join(folder, file), "wb") as f:
                        f.write(self.images[(file, kind)])


def make_images(shadelab, assignment, tmp):
    """The PNGs of the class, made with the offline CLI (`shadelab render|fill`)."""
    out = {}
    sphere, fill = assignment["scenes"]
    for kind, patch in (("perfect", {}), ("gouraud", {"shading": "gouraud"}),
                        ("flat", {"shading": "flat"})):
        request = dict(sphere["request"], **patch)
        req_path = os.path.join(tmp, f"sphere_{kind}.json")
        with open(req_path, "w") as f:
            json.dump(request, f)
        png_path = req_path[:-5] + ".png"
        subprocess.run([shadelab, "render", req_path, "-o", png_path], check=True)
        with open(png_path, "rb") as f:
            out[("phong_sphere.png", kind)] = f.read()
    req_path = os.path.join(tmp, "fill.json")
    with open(req_path, "w") as f:
        json.dump(fill["request"], f)
    subprocess.run([shadelab, "fill", req_path, "-o", req_path[:-5] + ".png"], check=True)
    with open(req_path[:-5] + ".png", "rb") as f:
        out[("seed_fill.png", "perfect")] = f.read()
    out[("phong_sphere.png", "small")] = tiny_png(64, 64)
    out[("seed_fill.png", "jpeg")] = b"\xff\xd8\xff\xe0 this is a JPEG, honest"
    return out


class GradeClass(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = grading_server(ARGS.shadelab)
        cls.tmp = tempfile.mkdtemp(prefix="shadelab-class-")
        examples = os.path.join(ARGS.source, "examples")
        cls.grade_py = os.path.join(examples, "grade.py")
        cls.assignment_path = os.path.join(examples, "assignment.json")
        cls.assignment = load_json(cls.assignment_path)
        cls.fixture = ClassFixture(cls.assignment,
                                   make_images(ARGS.shadelab, cls.assignment, cls.tmp))
        cls.subs = os.path.join(cls.tmp, "class")
        cls.fixture.write(cls.subs)
        cls.runs = {}
        for lang in ("en", "ru"):
            out = os.path.join(cls.tmp, f"out_{lang}")
            cls.runs[lang] = (out, subprocess.run(
                [sys.executable, cls.grade_py, "--url", cls.server.url, "--assignment",
                 cls.assignment_path, "--submissions", cls.subs, "--out", out, "--lang", lang,
                 "--jobs", "4"], capture_output=True, text=True, timeout=300))

        # The same class in two worker processes of two threads (variants fetched in batches,
        # requests pipelined): the same grades and texts.
        cls.processes_out = os.path.join(cls.tmp, "out_processes")
        cls.processes_run = subprocess.run(
            [sys.executable, cls.grade_py, "--url", cls.server.url, "--assignment",
             cls.assignment_path, "--submissions", cls.subs, "--out", cls.processes_out,
             "--lang", "en", "--jobs", "2", "--processes", "2", "--quiet"],
            capture_output=True, text=True, timeout=300)

        cls.sample_out = os.path.join(cls.tmp, "out_sample")
        cls.sample_run = subprocess.run(
            [sys.executable, cls.grade_py, "--url", cls.server.url, "--assignment",
             cls.assignment_path, "--submissions", os.path.join(examples, "submissions"),
             "--out", cls.sample_out], capture_output=True, text=True, timeout=300)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def results(self, student, lang="en"):
        return load_json(os.path.join(self.runs[lang][0], student, "results.json"))

    def graded_tests(self, student, lang="en"):
        ids = ["1.1", "1.2", "1.3", "phong_sphere", "seed_fill"]
        return dict(zip(ids, self.results(student, lang)["tests"]))

    def test_runs_succeeded(self):
        for lang, (out, run) in self.runs.items():
            self.assertEqual(run.returncode, 0, run.stderr)
            self.assertNotIn("Traceback", run.stderr)
            with open(os.path.join(out, "summary.csv"), encoding="utf-8") as f:
                rows = f.read().splitlines()
            self.assertEqual(len(rows), 1 + len(self.fixture.students))
            self.assertEqual(sorted(rows[1:]), rows[1:])  # sorted by student at the end

    def test_worker_processes_grade_the_same(self):
        self.assertEqual(self.processes_run.returncode, 0, self.processes_run.stderr)
        for student in self.fixture.students:
            with open(os.path.join(self.processes_out, student, "results.json"),
                      encoding="utf-8") as f:
                got = json.load(f)
            want = self.results(student)
            self.assertEqual((got["score"], got["tests"]), (want["score"], want["tests"]),
                             student)
        with open(os.path.join(self.processes_out, "summary.csv"), encoding="utf-8") as f, \
                open(os.path.join(self.runs["en"][0], "summary.csv"), encoding="utf-8") as g:
            self.assertEqual(f.read(), g.read())

    def test_the_sample_class_gets_the_grades_its_readme_gives(self):
        self.assertEqual(self.sample_run.returncode, 0, self.sample_run.stderr)
        totals = {s: load_json(os.path.join(self.sample_out, s, "results.json"))["score"]
                  for s in ("perfect", "typical_mistakes", "careless")}
        self.assertEqual(totals, {"perfect": 10, "typical_mistakes": 7, "careless": 4.5})

    def test_every_grade_is_the_instructors(self):
        for lang in ("en", "ru"):
            for student, expected in self.fixture.expected.items():
                tests = self.graded_tests(student, lang)
                got = {k: t["score"] for k, t in tests.items()}
                self.assertEqual(got, {k: float(v) for k, v in expected.items()},
                                 f"{student} ({lang}): " +
                                 "\n".join(t["output"] for t in tests.values()))
                self.assertAlmostEqual(self.results(student, lang)["score"],
                                       sum(expected.values()), places=6)

    def test_every_lost_point_names_its_reason(self):
        for lang in ("en", "ru"):
            lost_header = "Points lost:" if lang == "en" else "Снятые баллы:"
            for student in self.fixture.students:
                for test in self.results(student, lang)["tests"]:
                    if test["score"] < test["max_score"] and "missing" not in test["tags"] \
                            and "unreadable" not in test["tags"]:
                        self.assertIn(lost_header, test["output"], f"{student}: {test}")

    def test_diagnosis_names_the_numbers_of_its_own_problem(self):
        cases = {"angle_sign": ("1.1", "angle_sign", ["60"]),
                 "radians": ("1.1", "radians_for_degrees", ["60"]),
                 "transposed": ("1.2", "transposed", []),
                 "translation_order": ("1.2", "translation_order", ["5"]),
                 "axis_not_normalized": ("1.3", "axis_not_normalized", ["3", "4"]),
                 "translation_misplaced": ("1.2", "translation_misplaced", []),
                 "through_point_ignored": ("1.2", "through_point_ignored", ["(5, 5, 5)"])}
        for student, (pid, code, numbers) in cases.items():
            for lang in ("en", "ru"):
                test = self.graded_tests(student, lang)[pid]
                self.assertIn(code, test["tags"], test)
                for number in numbers:
                    self.assertIn(number, test["output"])
        # The entries a mistake changes are listed with their right values (the reference's).
        request = next(p["request"] for p in self.assignment["problems"] if p["id"] == "1.2")
        right = reference.answer(request)
        wrong = reference.answer(request, ["through_point_ignored"])
        for lang in ("en", "ru"):
            out = self.graded_tests("through_point_ignored", lang)["1.2"]["output"]
            for i, j in ((1, 3), (2, 3)):
                self.assertNotEqual(right["matrix"][i][j], wrong["matrix"][i][j])
                self.assertIn(f"{right['matrix'][i][j]:.4f}", out)
            for k in (1, 2):
                self.assertIn(f"{right['point'][k]:.4f}", out)
        # The other problems of the same student are untouched.
        self.assertEqual(self.graded_tests("radians")["1.2"]["tags"], [])

    def test_pairs_are_both_named(self):
        test = self.graded_tests("transposed_and_angle_sign")["1.2"]
        self.assertIn("transposed", test["tags"])
        self.assertIn("angle_sign", test["tags"])
        for lang in ("en", "ru"):
            test = self.graded_tests("through_point_ignored_and_radians", lang)["1.2"]
            self.assertIn("through_point_ignored", test["tags"])
            self.assertIn("radians_for_degrees", test["tags"])

    def test_missing_parts_and_shapes(self):
        self.assertIn("point_missing", self.graded_tests("no_point")["1.1"]["tags"])
        self.assertIn("matrix_missing", self.graded_tests("no_matrix")["1.2"]["tags"])
        self.assertIn("matrix_shape", self.graded_tests("three_by_three")["1.1"]["tags"])
        self.assertEqual(
            self.graded_tests("no_answer")["1.3"]["output"],
            'answers.json has no answer to problem 1.3 (expected {"1.3": {"matrix": [...], '
            '"point": [...]}}).')
        self.assertEqual(
            self.graded_tests("no_answer", "ru")["1.3"]["output"],
            'В answers.json нет ответа на задачу 1.3 (ожидается {"1.3": {"matrix": [...], '
            '"point": [...]}}).')

    def test_unreadable_work_is_shown_as_read(self):
        out = self.graded_tests("typo")["1.1"]["output"]
        self.assertIn("The matrix of problem 1.1 could not be read, so it was graded as missing:",
                      out)
        self.assertIn('row 2, column 3 of the matrix (you wrote "-sqr(3)/2")', out)
        out_ru = self.graded_tests("typo", "ru")["1.1"]["output"]
        self.assertIn("Матрица в задаче 1.1 не прочитана, поэтому засчитана как отсутствующая:",
                      out_ru)
        broken = self.graded_tests("broken_json")
        self.assertIn("answers.json is not valid JSON (", broken["1.1"]["output"])
        self.assertEqual(broken["phong_sphere"]["score"], 2)  # the images are still graded
        self.assertIn("it holds a list", self.graded_tests("not_an_object")["1.1"]["output"])

    def test_images(self):
        gouraud = self.graded_tests("gouraud")["phong_sphere"]
        self.assertIn("gouraud_for_phong", gouraud["tags"])
        self.assertIn("Your image matches Gouraud shading, but Phong shading was asked.",
                      gouraud["output"])
        self.assertIn('src="data:image/png;base64,', gouraud["output"])  # the diff, inline
        self.assertTrue(os.path.exists(os.path.join(self.runs["en"][0], "gouraud",
                                                    "phong_sphere_diff.png")))
        gouraud_ru = self.graded_tests("gouraud", "ru")["phong_sphere"]
        self.assertIn("Ваше изображение совпадает с закраской Гуро", gouraud_ru["output"])
        self.assertIn("- -1 б.: Ваше изображение совпадает с закраской Гуро",
                      gouraud_ru["output"].replace("<li>", "- ").replace("</li>", ""))
        self.assertIn("flat_for_phong", self.graded_tests("flat")["phong_sphere"]["tags"])
        bad = self.graded_tests("bad_images")
        self.assertIn("64x64", bad["phong_sphere"]["output"])
        self.assertIn("not a PNG", bad["seed_fill"]["output"])
        self.assertEqual(self.graded_tests("no_images")["seed_fill"]["output"],
                         "No image seed\\_fill.png was submitted.")  # Markdown

    def test_russian_feedback_is_russian(self):
        for student in ("angle_sign", "transposed", "no_point"):
            for test in self.results(student, "ru")["tests"]:
                if test["score"] < test["max_score"]:
                    self.assertRegex(test["output"], "[а-яА-Я]{4,}")
                    self.assertNotIn("Points lost", test["output"])


if __name__ == "__main__":
    ARGS, unittest_argv = command_line()
    unittest.main(argv=unittest_argv, verbosity=2)
