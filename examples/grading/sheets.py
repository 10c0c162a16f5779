"""A student's problem sheet: the problems of their variant in Russian and English as LaTeX
documents (the service's problem texts, and each problem's data as a formula), and the same
as JSON for other tools."""

import os

from .formats import write_json
from .texts import text

_LATEX_SPECIAL = {"\\": r"\textbackslash{}", "{": r"\{", "}": r"\}", "$": r"\$", "&": r"\&",
                  "#": r"\#", "_": r"\_", "%": r"\%", "~": r"\textasciitilde{}",
                  "^": r"\textasciicircum{}", "°": r"\ensuremath{^\circ}",
                  "√": r"\ensuremath{\sqrt{}}", "·": r"\ensuremath{\cdot}",
                  "−": "-"}


def latex_escape(value):
    return "".join(_LATEX_SPECIAL.get(c, c) for c in str(value))


def _num(value):
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    return str(value)


def _vector(values):
    return r"\begin{pmatrix}" + r" \\ ".join(_num(v) for v in values) + r"\end{pmatrix}"


def problem_formula(request, lang="en"):
    """The data of a /v1/transform request as a LaTeX formula (point, axis, centre, angle)."""
    parts = []
    if "point" in request:
        parts.append("p = " + _vector(request["point"]))
    rotation = request.get("rotation")
    if isinstance(rotation, dict):
        axis = rotation.get("axis")
        if isinstance(axis, str):
            parts.append(r"\text{" + text(lang, "sheet_axis") + "} " + axis.upper())
        elif isinstance(axis, list):
            parts.append("u = " + _vector(axis))
        if "through" in rotation:
            parts.append("c = " + _vector(rotation["through"]))
        if "angle_deg" in rotation:
            parts.append(r"\theta = " + _num(rotation["angle_deg"]) + r"^\circ")
    return r"\[ " + r",\quad ".join(parts) + r" \]" if parts else ""


def sheet_latex(student, problems, assignment, lang):
    preamble = [r"\documentclass[a4paper,11pt]{article}", r"\usepackage[utf8]{inputenc}"]
    if lang == "ru":
        preamble += [r"\usepackage[T2A]{fontenc}", r"\usepackage[russian]{babel}"]
    preamble += [r"\usepackage{amsmath}", r"\begin{document}",
                 r"\section*{" + latex_escape(assignment.get("title", "")) + "}",
                 r"\subsection*{" + latex_escape(text(lang, "sheet_title", student=student)) + "}",
                 latex_escape(text(lang, "sheet_intro")), "", r"\begin{enumerate}"]
    body = []
    for p in problems:
        statement = p.get("text_ru" if lang == "ru" else "text_en") or p.get("text_en", "")
        body.append(r"\item[" + latex_escape(p["id"]) + "] (" + _num(p.get("points", 1)) + " "
                    + latex_escape(text(lang, "sheet_points")) + ") " + latex_escape(statement))
        formula = problem_formula(p["request"], lang)
        if formula:
            body.append(formula)
    body.append(r"\end{enumerate}")
    scenes = assignment.get("scenes") or []
    if scenes:
        body.append(r"\subsection*{" + latex_escape(text(lang, "sheet_images")) + "}")
        body.append(r"\begin{itemize}")
        for s in scenes:
            name = s.get("name_ru" if lang == "ru" else "name") or s.get("name", "")
            body.append(r"\item \texttt{" + latex_escape(s["file"]) + "}: " + latex_escape(name))
        body.append(r"\end{itemize}")
    return "\n".join(preamble + body + [r"\end{document}", ""])


def write_sheets(out_dir, student, problems, assignment, seed):
    for lang in ("en", "ru"):
        with open(os.path.join(out_dir, f"sheet_{lang}.tex"), "w", encoding="utf-8") as f:
            f.write(sheet_latex(student, problems, assignment, lang))
    write_json(os.path.join(out_dir, "sheet.json"), {
        "student": student,
        "seed": None if seed is None else str(seed),
        "problems": [{"id": p["id"], "points": p.get("points", 1),
                      "text_en": p.get("text_en", ""), "text_ru": p.get("text_ru", ""),
                      "latex": problem_formula(p["request"]), "request": p["request"]}
                     for p in problems],
        "images": [{"id": s["id"], "file": s["file"], "name": s.get("name", "")}
                   for s in assignment.get("scenes") or []],
        "answers_template": {p["id"]: {"matrix": [["", "", "", ""] for _ in range(4)],
                                       **({"point": ["", "", ""]} if "point" in p["request"]
                                          else {})}
                             for p in problems},
    }, indent=2)
