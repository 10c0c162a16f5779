"""A student's graded tests written in the platforms' documented formats: Gradescope's
results.json (autograder specifications) and PrairieLearn's external grader results.json."""

import base64
import html
import json
import os
import threading


def _md_block(output):
    """Plain feedback lines as Markdown: lists stay lists, other lines become paragraphs."""
    lines = []
    for line in output.splitlines():
        if line.startswith("- ") or line.startswith("  - "):
            if lines and not lines[-1].startswith("- "):
                lines.append("")
            lines.append(line.lstrip())
        else:
            if lines and not lines[-1].startswith("#"):
                lines.append("")
            lines.append(line.replace("*", "\\*").replace("_", "\\_"))
    return "\n".join(lines).strip()


def _html_block(output, png, label):
    """Feedback as HTML with the diff image inline (Gradescope has no image field)."""
    parts, items = [], []
    for line in output.splitlines():
        if line.startswith("- ") or line.startswith("  - "):
            items.append(f"<li>{html.escape(line.lstrip()[2:])}</li>")
            continue
        if items:
            parts.append("<ul>" + "".join(items) + "</ul>")
            items = []
        parts.append(f"<p>{html.escape(line)}</p>")
    if items:
        parts.append("<ul>" + "".join(items) + "</ul>")
    parts.append(f'<p><img alt="{html.escape(label)}" src="data:image/png;base64,'
                 f'{base64.b64encode(png).decode("ascii")}"></p>')
    return "\n".join(parts)


def gradescope_results(graded, execution_time=None, extra=None):
    """Gradescope's results.json: the total `score`, and one test per problem and image with
    name, number, score, max_score, status, output (Markdown; HTML with the diff image inline
    for an image that failed), visibility."""
    tests = []
    for n, t in enumerate(graded["tests"], start=1):
        tests.append({
            "name": t["name"],
            "number": str(n),
            "score": t["score"],
            "max_score": t["max_score"],
            "status": "passed" if t["passed"] else "failed",
            "output": (_html_block(t["output"], t["diff_png"], f"{t['id']}_diff.png")
                       if t.get("diff_png") else _md_block(t["output"])),
            "output_format": "html" if t.get("diff_png") else "md",
            "tags": sorted(set(t["codes"])),
            "visibility": "visible",
        })
    results = {
        "score": graded["score"],
        "output": graded["output"],
        "output_format": "text",
        "visibility": "visible",
        "stdout_visibility": "hidden",
        "tests": tests,
    }
    if execution_time is not None:
        results["execution_time"] = round(execution_time, 3)
    if extra:
        results["extra_data"] = extra
    return results


def prairielearn_results(graded, gradable=True, message=None):
    """PrairieLearn's external grader results.json: score 0..1, tests with points, messages and
    the diff image of a failed scene as a data URI."""
    if not gradable:
        return {"gradable": False, "message": message or graded.get("output", ""),
                "tests": []}
    tests = []
    for t in graded["tests"]:
        test = {"name": t["name"], "description": t["name"].split(": ", 1)[-1],
                "points": t["score"], "max_points": t["max_score"],
                "message": t["output"], "output": ""}
        if t.get("diff_png"):
            test["images"] = [{"label": f"{t['id']}_diff.png",
                               "url": "data:image/png;base64," +
                                      base64.b64encode(t["diff_png"]).decode("ascii")}]
        tests.append(test)
    max_score = graded["max_score"]
    return {"gradable": True,
            "score": round(graded["score"] / max_score, 6) if max_score else 0.0,
            "message": message or graded["output"],
            "tests": tests}


def write_json(path, document, indent=None):
    """Writes atomically (a reader never sees half a file). Compact by default: json's C
    encoder serves only unindented output, and a class writes thousands of these."""
    tmp = f"{path}.tmp{os.getpid()}.{threading.get_ident()}"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(json.dumps(document, indent=indent, ensure_ascii=False))
        f.write("\n")
    os.replace(tmp, path)
