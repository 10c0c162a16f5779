#!/usr/bin/env python3
"""The platform bundles run in the platforms' documented layouts against the real service:

- Gradescope: examples/gradescope/make_bundle.py writes <root>/source, the test lays out
  <root>/submission and <root>/submission_metadata.json as Gradescope does, runs
  `run_autograder` (AUTOGRADER_ROOT=<root>) and checks <root>/results/results.json against a
  JSON Schema of Gradescope's documented format and the grades;
- PrairieLearn: examples/prairielearn/make_course.py assembles the course; the question's
  server.py generate() gets a variant from the service, the test lays out /grade as
  PrairieLearn's external grader does (data/data.json, student/, tests/, serverFilesCourse/),
  runs the entry point (GRADE_ROOT=<root>) and checks results/results.json against a JSON
  Schema of PrairieLearn's documented format; server.py grade() is run on the same answers.

    python3 bundles_server_test.py --shadelab build/ci/server/shadelab --source .
"""

import base64
import hashlib
import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest
import urllib.parse
import urllib.request

import jsonschema

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import reference  # noqa: E402
from server_helper import command_line, grading_server, load_json  # noqa: E402

ARGS = None  # the command line (server_helper.command_line), set in __main__


def variant(url, salt, student, query):
    """The student's problems, with the seed derived here as documented (SHA-256)."""
    seed = int(hashlib.sha256((salt + "\n" + student).encode()).hexdigest()[:16], 16)
    params = urllib.parse.urlencode(dict(query, seed=seed))
    with urllib.request.urlopen(f"{url}/v1/problems/rotation?{params}", timeout=30) as r:
        return json.load(r)["problems"]


def render(shadelab, request, path):
    with open(path + ".json", "w") as f:
        json.dump(request, f)
    subprocess.run([shadelab, "render", path + ".json", "-o", path], check=True)
    with open(path, "rb") as f:
        return f.read()


class Bundles(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = grading_server(ARGS.shadelab)
        cls.tmp = tempfile.mkdtemp(prefix="shadelab-bundles-")
        cls.examples = os.path.join(ARGS.source, "examples")
        cls.gradescope_schema = load_json(os.path.join(HERE, "schemas",
                                                  "gradescope_results.schema.json"))
        cls.prairielearn_schema = load_json(os.path.join(HERE, "schemas",
                                                    "prairielearn_results.schema.json"))

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    # ---- Gradescope ---------------------------------------------------------------------------

    def gradescope_root(self, name, assignment, url, email):
        root = os.path.join(self.tmp, name)
        subprocess.run([sys.executable, os.path.join(self.examples, "gradescope",
                                                     "make_bundle.py"),
                        "--assignment", assignment, "--url", url, "--dir",
                        os.path.join(root, "source")], check=True)
        os.makedirs(os.path.join(root, "submission"))
        with open(os.path.join(root, "submission_metadata.json"), "w") as f:
            json.dump({"id": 1, "created_at": "2026-12-17T10:00:00Z", "assignment": {},
                       "users": [{"email": email, "id": 42, "name": "A. Student"}]}, f)
        return root

    def run_autograder(self, root):
        env = dict(os.environ, AUTOGRADER_ROOT=root)
        return subprocess.run([os.path.join(root, "source", "run_autograder")], env=env,
                              capture_output=True, text=True, timeout=120, cwd=root)

    def test_gradescope_variant_per_student(self):
        assignment_path = os.path.join(self.examples, "assignment_variants.json")
        assignment = load_json(assignment_path)
        email = "alice@example.org"
        root = self.gradescope_root("gs_alice", assignment_path, self.server.url, email)
        filters = assignment["variants"]["filters"]
        problems = variant(self.server.url, assignment["variants"]["salt"], email, {
            "kinds": ",".join(f"{k}:{n}" for k, n in filters["counts"].items()),
            "angles": ",".join(str(a) for a in filters["angles_deg"])})
        self.assertEqual([p["kind"] for p in problems], ["x", "point", "arbitrary"])
        answers = {f"v{k}": reference.answer(p["request"]) for k, p in enumerate(problems, 1)}
        answers["v2"] = reference.answer(problems[1]["request"], ["transposed"])
        with open(os.path.join(root, "submission", "answers.json"), "w") as f:
            json.dump(answers, f)
        sphere = assignment["scenes"][0]
        render(ARGS.shadelab, dict(sphere["request"], shading="gouraud"),
               os.path.join(root, "submission", "phong_sphere.png"))
        run = self.run_autograder(root)
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
        results = load_json(os.path.join(root, "results", "results.json"))
        jsonschema.validate(results, self.gradescope_schema)
        scores = [t["score"] for t in results["tests"]]
        # v2 transposed: -50 % of 2; the sphere in Gouraud earns half; no seed_fill.png.
        self.assertEqual(scores, [2, 1, 2, 1, 0])
        self.assertEqual(results["score"], 6)
        self.assertEqual([t["status"] for t in results["tests"]],
                         ["passed", "failed", "passed", "failed", "failed"])
        self.assertIn("transposed", results["tests"][1]["tags"])
        self.assertEqual(results["tests"][4]["output"], "No image seed\\_fill.png was submitted.")
        self.assertEqual(results["extra_data"]["student"], email)
        self.assertTrue(os.path.exists(os.path.join(root, "results", "phong_sphere_diff.png")))

    def test_gradescope_unreachable_service_writes_no_results(self):
        root = self.gradescope_root("gs_down", os.path.join(self.examples, "assignment.json"),
                                    "http://127.0.0.1:9", "bob@example.org")
        shutil.copy(os.path.join(self.examples, "submissions", "perfect", "answers.json"),
                    os.path.join(root, "submission"))
        run = self.run_autograder(root)
        self.assertEqual(run.returncode, 2)
        self.assertIn("cannot reach the shadelab service", run.stdout)
        self.assertFalse(os.path.exists(os.path.join(root, "results", "results.json")))

    # ---- PrairieLearn -------------------------------------------------------------------------

    def course(self):
        if not hasattr(self, "_course"):
            course = os.path.join(self.tmp, "course")
            subprocess.run([sys.executable, os.path.join(self.examples, "prairielearn",
                                                         "make_course.py"),
                            "--url", self.server.url, "--out", course], check=True)
            Bundles._course = course
        return self._course

    def server_py(self):
        path = os.path.join(self.course(), "questions", "shadelabRotation", "server.py")
        spec = importlib.util.spec_from_file_location("pl_server", path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module

    def generated(self, seed):
        data = {"params": {}, "correct_answers": {}, "variant_seed": seed,
                "options": {"server_files_course_path":
                            os.path.join(self.course(), "serverFilesCourse")},
                "submitted_answers": {}, "format_errors": {}, "partial_scores": {},
                "feedback": {}, "score": 0}
        self.server_py().generate(data)
        return data

    def grade_root(self, name, data, files):
        root = os.path.join(self.tmp, name)
        question = os.path.join(self.course(), "questions", "shadelabRotation")
        shutil.copytree(os.path.join(question, "tests"), os.path.join(root, "tests"))
        shutil.copytree(os.path.join(self.course(), "serverFilesCourse", "shadelab_grader"),
                        os.path.join(root, "serverFilesCourse", "shadelab_grader"))
        os.makedirs(os.path.join(root, "data"))
        os.makedirs(os.path.join(root, "student"))
        with open(os.path.join(root, "data", "data.json"), "w") as f:
            json.dump(data, f)
        for file, content in files.items():
            with open(os.path.join(root, "student", file), "wb") as f:
                f.write(content)
        env = dict(os.environ, GRADE_ROOT=root)
        run = subprocess.run([os.path.join(root, "serverFilesCourse", "shadelab_grader",
                                           "run.sh")], env=env, capture_output=True,
                             text=True, timeout=120)
        self.assertNotIn("Traceback", run.stderr)
        results = load_json(os.path.join(root, "results", "results.json"))
        jsonschema.validate(results, self.prairielearn_schema)
        return results

    def test_prairielearn_external_grader(self):
        data = self.generated(98765)
        params = data["params"]["shadelab"]
        problems = params["problems"]
        self.assertEqual([p["kind"] for p in problems], ["x", "point"])
        self.assertEqual(params["files"], "phong_sphere.png")
        # The variant is the documented derivation from PrairieLearn's variant seed.
        pl_assignment = load_json(os.path.join(self.course(), "questions", "shadelabRotation",
                                          "tests", "assignment.json"))
        filters = pl_assignment["variants"]["filters"]
        again = variant(self.server.url, pl_assignment["variants"]["salt"], "98765", {
            "kinds": ",".join(f"{k}:{n}" for k, n in filters["counts"].items()),
            "angles": ",".join(str(a) for a in filters["angles_deg"])})
        self.assertEqual([p["request"] for p in problems], [p["request"] for p in again])
        self.assertNotEqual(self.generated(98766)["params"]["shadelab"]["problems"], problems)

        answers = {p["id"]: reference.answer(p["request"]) for p in problems}
        sphere = pl_assignment["scenes"][0]
        gouraud = render(ARGS.shadelab, dict(sphere["request"], shading="gouraud"),
                         os.path.join(self.tmp, "pl_gouraud.png"))
        results = self.grade_root("pl_ok", data, {
            "answers.json": json.dumps(answers).encode(), "phong_sphere.png": gouraud})
        self.assertTrue(results["gradable"])
        self.assertAlmostEqual(results["score"], 5 / 6, places=6)  # the sphere earns half
        self.assertEqual([t["points"] for t in results["tests"]], [2, 2, 1])
        image = results["tests"][2]["images"][0]
        self.assertEqual(image["label"], "phong_sphere_diff.png")
        self.assertTrue(image["url"].startswith("data:image/png;base64,iVBORw0KGgo"))
        self.assertIn("Gouraud", results["tests"][2]["message"])

        broken = self.grade_root("pl_broken", data, {"answers.json": b'{"v1": ',
                                                     "phong_sphere.png": gouraud})
        self.assertFalse(broken["gradable"])
        self.assertIn("answers.json is not valid JSON", broken["message"])

        typo = dict(answers, v1=dict(answers["v1"], point=["10", "five", 1]))
        unreadable = self.grade_root("pl_typo", data, {
            "answers.json": json.dumps(typo).encode(), "phong_sphere.png": gouraud})
        self.assertFalse(unreadable["gradable"])
        self.assertIn('coordinate y of the point (you wrote "five")', unreadable["message"])

    def test_prairielearn_service_down_costs_no_attempt(self):
        data = self.generated(5)
        course_config = os.path.join(self.course(), "serverFilesCourse", "shadelab_grader",
                                     "config.json")
        root = os.path.join(self.tmp, "pl_down")
        shutil.copytree(os.path.join(self.course(), "questions", "shadelabRotation", "tests"),
                        os.path.join(root, "tests"))
        grader = os.path.join(root, "serverFilesCourse", "shadelab_grader")
        shutil.copytree(os.path.dirname(course_config), grader)
        with open(os.path.join(grader, "config.json"), "w") as f:
            json.dump({"url": "http://127.0.0.1:9", "retries": 0}, f)
        os.makedirs(os.path.join(root, "data"))
        os.makedirs(os.path.join(root, "student"))
        with open(os.path.join(root, "data", "data.json"), "w") as f:
            json.dump(data, f)
        answers = {p["id"]: reference.answer(p["request"])
                   for p in data["params"]["shadelab"]["problems"]}
        with open(os.path.join(root, "student", "answers.json"), "w") as f:
            json.dump(answers, f)
        run = subprocess.run([os.path.join(grader, "run.sh")],
                             env=dict(os.environ, GRADE_ROOT=root), capture_output=True,
                             text=True, timeout=60)
        self.assertEqual(run.returncode, 2)
        results = load_json(os.path.join(root, "results", "results.json"))
        jsonschema.validate(results, self.prairielearn_schema)
        self.assertFalse(results["gradable"])
        self.assertIn("costs no attempt", results["message"])

    def test_prairielearn_server_grade(self):
        module = self.server_py()
        data = self.generated(4242)
        problems = data["params"]["shadelab"]["problems"]
        answers = {problems[0]["id"]: reference.answer(problems[0]["request"], ["angle_sign"]),
                   problems[1]["id"]: reference.answer(problems[1]["request"])}
        data["submitted_answers"] = {"_files": [{"name": "answers.json", "contents": base64.
                                                 b64encode(json.dumps(answers).encode()).decode()}]}
        module.parse(data)
        self.assertEqual(data["format_errors"], {})
        module.grade(data)
        # angle_sign costs 50 % under the template's per_mistake policy.
        self.assertEqual(data["partial_scores"]["v1"]["score"], 0.5)
        self.assertIn("Points lost:", data["partial_scores"]["v1"]["feedback"])
        self.assertEqual(data["partial_scores"]["v2"]["score"], 1.0)
        self.assertAlmostEqual(data["score"], 0.75)
        data["submitted_answers"]["_files"][0]["contents"] = base64.b64encode(b"{oops").decode()
        data["format_errors"] = {}
        module.parse(data)
        self.assertIn("answers.json is not valid JSON", data["format_errors"]["answers.json"])


if __name__ == "__main__":
    ARGS, unittest_argv = command_line()
    unittest.main(argv=unittest_argv, verbosity=2)
