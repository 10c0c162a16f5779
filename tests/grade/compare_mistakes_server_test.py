#!/usr/bin/env python3
"""POST /v1/compare with the mistakes an assignment lists, against the real service, in English
and Russian, and the same through examples/grade.py.

    python3 compare_mistakes_server_test.py --shadelab build/ci/server/shadelab --source .

The images are made with the offline CLI (`shadelab render`); the figures a default message must
name (failed pixels, their percentage, PSNR against the asked and the mistaken reference) are
computed here from the PNGs by brute force (each pixel's channels, its 3x3 neighbourhood for the
aliasing tolerance), not taken from the service."""

import base64
import copy
import json
import math
import re
import os
import shutil
import subprocess
import sys
import tempfile
import unittest
import urllib.error
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from server_helper import Server, command_line, load_json, read_png, tiny_png  # noqa: E402

ARGS = None  # the command line (server_helper.command_line), set in __main__


def figures(reference_png, candidate_png, threshold=0.02, aliasing=False):
    """(pixels failed, percent failed, PSNR or None) of candidate against reference."""
    w, h, ref = read_png(reference_png)
    w2, h2, cand = read_png(candidate_png)
    assert (w, h) == (w2, h2)
    limit = threshold * 255
    failed, square = 0, 0
    for y in range(h):
        for x in range(w):
            c = cand[y][3 * x:3 * x + 3]
            r = ref[y][3 * x:3 * x + 3]
            square += sum((a - b) ** 2 for a, b in zip(c, r))
            if all(abs(a - b) <= limit for a, b in zip(c, r)):
                continue
            if aliasing and any(
                    all(abs(a - b) <= limit for a, b in zip(c, ref[yy][3 * xx:3 * xx + 3]))
                    for yy in range(max(0, y - 1), min(h, y + 2))
                    for xx in range(max(0, x - 1), min(w, x + 2))):
                continue
            failed += 1
    rmse = math.sqrt(square / (w * h * 3)) / 255
    return failed, 100.0 * failed / (w * h), (20 * math.log10(1 / rmse) if rmse else None)


class CompareMistakes(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = Server(ARGS.shadelab)
        cls.tmp = tempfile.mkdtemp(prefix="shadelab-mistakes-")
        cls.assignment = load_json(os.path.join(ARGS.source, "examples", "assignment.json"))
        cls.scene = cls.assignment["scenes"][0]
        assert cls.scene["request"]["shading"] == "phong"
        cls.png = {}
        for shading in ("phong", "gouraud", "flat"):
            path = os.path.join(cls.tmp, f"{shading}.json")
            with open(path, "w") as f:
                json.dump(dict(cls.scene["request"], shading=shading), f)
            subprocess.run([ARGS.shadelab, "render", path, "-o", path[:-5] + ".png"], check=True)
            with open(path[:-5] + ".png", "rb") as f:
                cls.png[shading] = f.read()

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def compare(self, candidate, mistakes=None, headers=None, **fields):
        body = {"kind": "render", "request": self.scene["request"],
                "candidate_png_base64": base64.b64encode(self.png[candidate]).decode()}
        if mistakes is not None:
            body["mistakes"] = mistakes
        body.update(fields)
        request = urllib.request.Request(
            self.server.url + "/v1/compare", data=json.dumps(body).encode(), method="POST",
            headers={"Content-Type": "application/json", **(headers or {})})
        try:
            with urllib.request.urlopen(request, timeout=60) as response:
                return response.status, json.load(response)
        except urllib.error.HTTPError as error:
            return error.code, json.load(error)

    LISTED = [{"code": "gouraud_for_phong", "request_patch": {"shading": "gouraud"}},
              {"code": "flat_for_phong", "request_patch": {"shading": "flat"}}]

    def test_default_message_names_the_change_and_the_figures(self):
        failed, percent, psnr = figures(self.png["phong"], self.png["flat"])
        _, _, psnr_mistake = figures(self.png["flat"], self.png["flat"])
        self.assertIsNone(psnr_mistake)  # the CLI and the service render the same bytes
        for lang, headers in (("en", {}), ("ru", {}), ("ru", {"Accept-Language": "ru-RU, en;q=0.5"})):
            fields = {} if headers else {"lang": lang}
            status, answer = self.compare("flat", self.LISTED, headers, **fields)
            self.assertEqual(status, 200, answer)
            self.assertFalse(answer["pass"])
            self.assertEqual(answer["pixels_failed"], failed)
            mistake = answer["mistake"]
            self.assertEqual(mistake["code"], "flat_for_phong")
            self.assertEqual(mistake["message_source"], "default")
            self.assertEqual(mistake["changes"],
                             [{"pointer": "/shading", "asked": "phong", "instead": "flat"}])
            self.assertIsNone(mistake["psnr"])
            self.assertEqual(mistake["pixels_failed"], 0)
            text = mistake["message"]
            if lang == "en":
                self.assertIn('shading = "flat" instead of "phong"', text)
                self.assertIn("flat shading where Phong shading was asked", text)
                self.assertIn(f"{failed} of 16384 pixels ({percent:.2f} %) differ by more "
                              f"than 0.02", text)
                self.assertIn(f"(PSNR {psnr:.1f} dB)", text)
                self.assertIn("it is identical to the image with that change", text)
            else:
                self.assertIn('shading = "flat" вместо "phong"', text)
                self.assertIn("«однотонная закраска», а требовался метод «закраска Фонга»", text)
                self.assertIn(f"{failed} из 16384 пикселей ({percent:.2f} %) отличаются больше "
                              f"чем на 0.02", text)
                self.assertIn(f"(PSNR {psnr:.1f} дБ)", text)
                # Russian, but for the parameter, its values and PSNR.
                self.assertNotRegex(re.sub(r'PSNR|shading|"[a-z]+"', "", text), "[A-Za-z]{3,}")

    def test_the_figures_follow_the_options_and_the_mistaken_reference(self):
        # A looser threshold and the aliasing tolerance change the counts the message names.
        failed, percent, psnr = figures(self.png["phong"], self.png["gouraud"], 0.05, True)
        status, answer = self.compare("gouraud", self.LISTED, threshold=0.05,
                                      aliasing_tolerance=True)
        self.assertEqual(status, 200, answer)
        self.assertEqual(answer["pixels_failed"], failed)
        self.assertIn(f"{failed} of 16384 pixels ({percent:.2f} %) differ by more than 0.05",
                      answer["mistake"]["message"])
        self.assertIn(f"(PSNR {psnr:.1f} dB)", answer["mistake"]["message"])
        # The mistake a generic code names: the parameter, the values; no explanation invented.
        status, answer = self.compare(
            "gouraud", [{"code": "wrong_model", "request_patch": {"shading": "gouraud"}}])
        self.assertEqual(status, 200, answer)
        self.assertTrue(answer["mistake"]["message"].startswith(
            'Your image matches the asked scene with shading = "gouraud" instead of "phong". '
            "Against the asked image, "), answer["mistake"]["message"])

    def test_the_request_message_wins(self):
        own = [dict(self.LISTED[0], message="Gouraud, not Phong: see lecture 4.")]
        status, answer = self.compare("gouraud", own, lang="ru")
        self.assertEqual(status, 200, answer)
        self.assertEqual(answer["mistake"]["message"], "Gouraud, not Phong: see lecture 4.")
        self.assertEqual(answer["mistake"]["message_source"], "request")

    def test_no_mistake_and_no_list(self):
        status, answer = self.compare("phong", self.LISTED)
        self.assertEqual((status, answer["pass"], answer["mistake"]), (200, True, None))
        status, answer = self.compare("flat", self.LISTED[:1])  # flat is not Gouraud
        self.assertEqual((status, answer["pass"], answer["mistake"]), (200, False, None))
        status, answer = self.compare("flat")
        self.assertEqual(status, 200)
        self.assertNotIn("mistake", answer)  # the answer of a body without the list is as before

    def test_bad_lists_are_422_with_pointers(self):
        bad = [{"code": "gouraud_for_phong", "request_patch": {"shading": "gouraud"}, "x": 1},
               {"code": "gouraud_for_phong", "request_patch": {"shading": "flat"}},
               {"code": "Same", "request_patch": {"shading": "phong"}},
               {"code": "typo", "request_patch": {"shadng": "flat"}},
               {"code": "no_patch"}]
        status, answer = self.compare("flat", bad)
        self.assertEqual(status, 422, answer)
        pointers = {e["pointer"]: e["message"] for e in answer["errors"]}
        self.assertEqual(pointers, {
            "/mistakes/0/x": "unknown field",
            "/mistakes/1/code": "repeats the code of /mistakes/0",
            "/mistakes/2/code": "must be 1 to 64 of a-z, 0-9 and _, starting with a letter",
            "/mistakes/2/request_patch": "changes nothing in /request",
            "/mistakes/3/request_patch/shadng": "the patched request: unknown field",
            "/mistakes/4/request_patch": "is required"})
        status, answer = self.compare("flat", [self.LISTED[0]] * 11)
        self.assertEqual(status, 422)
        self.assertEqual(answer["errors"][0]["pointer"], "/mistakes")

    def test_every_listed_reference_counts_against_the_memory_budget(self):
        # A 1024x1024 fill compare fits in 96 MiB; with ten mistakes, each a reference held
        # from prepare on, it does not, and is refused at once rather than admitted.
        server = Server(ARGS.shadelab, ["--memory-budget", "96mb"])
        self.addCleanup(server.stop)
        body = {"kind": "fill", "request": {"width": 1024, "height": 1024, "background": [1, 1, 1]},
                "candidate_png_base64": base64.b64encode(tiny_png(1024, 1024)).decode()}

        def post(extra):
            request = urllib.request.Request(
                server.url + "/v1/compare", data=json.dumps(dict(body, **extra)).encode(),
                headers={"Content-Type": "application/json"})
            try:
                with urllib.request.urlopen(request, timeout=60) as response:
                    return response.status, json.load(response)
            except urllib.error.HTTPError as error:
                return error.code, json.load(error)
        status, answer = post({})
        self.assertEqual((status, answer["pass"]), (200, True))
        mistakes = [{"code": f"m{i}", "request_patch": {"background": [0, 0, i / 10]}}
                    for i in range(10)]
        status, answer = post({"mistakes": mistakes})
        self.assertEqual(status, 413, answer)
        self.assertIn("memory budget", answer["detail"])

    def test_grade_py_shows_the_default_unless_the_assignment_has_its_own(self):
        # The sample assignment without the flat mistake's messages and the Gouraud one's
        # Russian: the service's defaults stand in for exactly those.
        assignment = copy.deepcopy(self.assignment)
        assignment["scenes"] = [copy.deepcopy(self.scene)]
        for key in ("problems", "problem_set", "variants"):
            assignment.pop(key, None)
        for m in assignment["scenes"][0]["mistakes"]:
            if m["code"] == "flat_for_phong":
                m.pop("message")
                m.pop("message_ru")
            else:
                m.pop("message_ru")
        path = os.path.join(self.tmp, "assignment.json")
        with open(path, "w", encoding="utf-8") as f:
            json.dump(assignment, f, ensure_ascii=False)
        subs = os.path.join(self.tmp, "class")
        for student in ("flat", "gouraud"):
            os.makedirs(os.path.join(subs, student), exist_ok=True)
            with open(os.path.join(subs, student, self.scene["file"]), "wb") as f:
                f.write(self.png[student])
        failed, percent, _ = figures(self.png["phong"], self.png["flat"],
                                     self.scene.get("threshold", 0.02),
                                     self.scene.get("aliasing_tolerance", False))
        own_en = next(m["message"] for m in self.scene["mistakes"]
                      if m["code"] == "gouraud_for_phong")
        for lang in ("en", "ru"):
            out = os.path.join(self.tmp, "out_" + lang)
            run = subprocess.run(
                [sys.executable, os.path.join(ARGS.source, "examples", "grade.py"), "--url",
                 self.server.url, "--assignment", path, "--submissions", subs, "--out", out,
                 "--lang", lang, "--quiet"], capture_output=True, text=True, timeout=120)
            self.assertEqual(run.returncode, 0, run.stderr)

            def scene_test(student):
                with open(os.path.join(out, student, "results.json"), encoding="utf-8") as f:
                    return json.load(f)["tests"][0]
            flat, gouraud = scene_test("flat"), scene_test("gouraud")
            credit = {m["code"]: m.get("credit", 0) for m in self.scene["mistakes"]}
            points = self.scene["points"]
            self.assertEqual(flat["score"], credit["flat_for_phong"] * points)
            self.assertEqual(gouraud["score"], credit["gouraud_for_phong"] * points)
            self.assertIn("flat_for_phong", flat["tags"])
            if lang == "en":
                self.assertIn(f"{failed} of 16384 pixels ({percent:.2f} %)", flat["output"])
                self.assertIn(own_en, gouraud["output"])
            else:
                self.assertIn(f"{failed} из 16384 пикселей ({percent:.2f} %)", flat["output"])
                self.assertIn("совпадает с заданной сценой, в которой shading = \"gouraud\" "
                              "вместо \"phong\"", gouraud["output"].replace("&quot;", '"'))
                self.assertNotIn(own_en, gouraud["output"])


if __name__ == "__main__":
    ARGS, unittest_argv = command_line()
    unittest.main(argv=unittest_argv, verbosity=2)
