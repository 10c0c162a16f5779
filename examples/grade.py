#!/usr/bin/env python3
"""Grade a whole class with a running shadelab service, in one run.

    python3 examples/grade.py --url http://127.0.0.1:8080 --assignment examples/assignment.json \\
        --submissions examples/submissions --out grades [--lang ru] [--jobs 8] [--sheets]

The submissions folder holds one sub-folder per student, named by the student's id. Each may
contain
  answers.json  {"<problem id>": {"matrix": [[...4 rows of 4...]], "point": [x, y, z]}, ...}
                entries are numbers or strings as students write them ("sqrt(3)/2",
                "cos(pi/3)", "sin(60deg)", "-sqrt(2)/2", sums and products of these);
  <scene>.png   one PNG per scene the assignment lists (its "file").

The assignment is checked against examples/grading/assignment.schema.json before any request
(the field and the reason of every error are printed; unknown keys are errors). It lists
problems for everyone ("problems", or "problem_set" from GET /v1/problems/rotation), a variant
per student ("variants": a salt and filters; the seed of a student is the first 8 bytes,
big-endian, of SHA-256 of salt + "\\n" + student id), a credit policy per problem ("credit",
computed by the service), and images ("scenes", each with the mistakes it recognises and the
share of the points each still earns). The README's grading section documents every field.

Every problem is checked with POST /v1/check and every image with POST /v1/compare; the
feedback a student reads is the service's (diagnosis and lost credit, written for the actual
problem, in --lang; an image's matched mistake) and the assignment's own messages. Students are
graded --jobs at a time (in each of --processes worker processes), each thread on one kept-alive
connection with a student's requests pipelined; each student's results are written as soon as
they are graded:
  <out>/<student>/results.json   Gradescope's format (score, tests with name, score, max_score,
                                 status, output in Markdown, visibility)
  <out>/<student>/<scene>_diff.png  for every image that failed
  <out>/<student>/sheet_en.tex, sheet_ru.tex, sheet.json   with --sheets: the student's problems
  <out>/summary.csv              one row per student (rows appended as students finish, sorted
                                 by student at the end)
and a summary table is printed.

Exit status: 0 every student graded; 1 wrong command line or unreadable submissions folder;
2 the service cannot be reached or stays overloaded (503/429 retried --retries times after
their Retry-After); 3 the assignment is not valid (its schema), or the service refuses one of
its requests; 4 an unexpected error inside the script (reported in one line). Python standard
library only.
"""

import argparse
import concurrent.futures
import csv
import io
import json
import os
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from grading import core, formats, sheets  # noqa: E402
from grading.service import Client, ServiceError  # noqa: E402

EXIT_OK = 0
EXIT_USAGE = 1
EXIT_SERVICE = 2
EXIT_ASSIGNMENT = 3
EXIT_INTERNAL = 4


class UsageError(Exception):
    pass


class Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


def print_assignment_errors(path, errors, stream=None):
    stream = stream or sys.stderr
    print(f"grade.py: the assignment {path} is not valid:", file=stream)
    for pointer, reason in errors[:30]:
        print(f"  {pointer or '(the whole file)'}: {reason}", file=stream)
    if len(errors) > 30:
        print(f"  ... and {len(errors) - 30} more", file=stream)


class Summary:
    """summary.csv, a row appended as each student finishes (flushed at most every 0.5 s);
    sorted when the run ends."""

    def __init__(self, out_dir, header):
        self.path = os.path.join(out_dir, "summary.csv")
        self.header = header
        self.rows = []
        self.lock = threading.Lock()
        self.file = open(self.path, "w", newline="", encoding="utf-8")
        self.writer = csv.writer(self.file)
        self.writer.writerow(header)
        self.file.flush()
        self.flushed = time.monotonic()

    def add(self, row):
        with self.lock:
            self.rows.append(row)
            self.writer.writerow(row)
            # On disk within half a second of a student finishing, not one write per student.
            now = time.monotonic()
            if now - self.flushed >= 0.5:
                self.file.flush()
                self.flushed = now

    def finish(self):
        self.file.close()
        buffer = io.StringIO()
        writer = csv.writer(buffer)
        writer.writerow(self.header)
        for row in sorted(self.rows, key=lambda r: r[0]):
            writer.writerow(row)
        tmp = self.path + ".tmp"
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            f.write(buffer.getvalue())
        os.replace(tmp, self.path)


def grade_one(client, assignment, shared, student, args, variant=None):
    started = time.monotonic()
    problems, seed = variant or core.student_problems(client, assignment, shared, student)
    student_dir = os.path.join(args.submissions, student)
    student_out = os.path.join(args.out, student)
    os.makedirs(student_out, exist_ok=True)
    if args.sheets:
        sheets.write_sheets(student_out, student, problems, assignment, seed)
    graded = core.grade_student(client, assignment, problems, student_dir, args.lang)
    for t in graded["tests"]:
        if t.get("diff_png"):
            with open(os.path.join(student_out, f"{t['id']}_diff.png"), "wb") as f:
                f.write(t["diff_png"])
    extra = {"student": student}
    if seed is not None:
        extra["seed"] = str(seed)
    results = formats.gradescope_results(graded, time.monotonic() - started, extra)
    formats.write_json(os.path.join(student_out, "results.json"), results)
    return graded


def print_table(table):
    """An aligned table on stdout (the first row is the header)."""
    width = max(len(r) for r in table)
    table = [r + [""] * (width - len(r)) for r in table]
    widths = [max(len(r[i]) for r in table) for i in range(width)]
    for k, r in enumerate(table):
        print("  ".join(c.ljust(widths[0]) if i == 0 else c.rjust(widths[i])
                        for i, c in enumerate(r)))
        if k == 0:
            print("-" * (sum(widths) + 2 * (len(widths) - 1)))


def run(argv):
    parser = Parser(
        description="Grade a class with a shadelab service (POST /v1/check, /v1/compare) and "
                    "write Gradescope results.json files.")
    parser.add_argument("--url", help="service URL, e.g. http://127.0.0.1:8080 (required unless --check)")
    parser.add_argument("--assignment", required=True, help="assignment JSON file")
    parser.add_argument("--submissions", help="folder with one sub-folder per student")
    parser.add_argument("--out", help="folder for results (created)")
    parser.add_argument("--lang", choices=("en", "ru"),
                        help="language of the feedback (default: the assignment's, else en)")
    parser.add_argument("--jobs", type=int, default=8,
                        help="students graded at the same time (default 8)")
    parser.add_argument("--processes", type=int, default=1,
                        help="worker processes, each grading --jobs students at a time "
                             "(default 1; 2 or more spread the client's work over cores)")
    parser.add_argument("--sheets", action="store_true",
                        help="also write each student's problem sheet (sheet_en.tex, "
                             "sheet_ru.tex, sheet.json)")
    parser.add_argument("--students", help="grade only these students (comma-separated ids); "
                                           "with --sheets and no --submissions, write sheets "
                                           "for them")
    parser.add_argument("--check", action="store_true",
                        help="only validate the assignment (no request) and exit")
    parser.add_argument("--retries", type=int, default=5,
                        help="retries of a 503/429 answer (default 5)")
    parser.add_argument("--max-wait", type=float, default=30.0,
                        help="longest wait between retries in seconds (default 30)")
    parser.add_argument("--timeout", type=float, default=120.0,
                        help="seconds to wait for one answer (default 120)")
    parser.add_argument("--quiet", action="store_true", help="no summary table on stdout")
    try:
        args = parser.parse_args(argv)
    except UsageError as error:
        print(f"grade.py: {error}\n{parser.format_usage().strip()}", file=sys.stderr)
        return EXIT_USAGE
    if not 1 <= args.jobs <= 256 or not 1 <= args.processes <= 64:
        print("grade.py: --jobs must be 1..256 and --processes 1..64", file=sys.stderr)
        return EXIT_USAGE

    assignment, errors = core.load_assignment(args.assignment)
    if errors:
        print_assignment_errors(args.assignment, errors)
        return EXIT_ASSIGNMENT
    if args.check:
        print(f"grade.py: the assignment {args.assignment} is valid")
        return EXIT_OK
    args.lang = args.lang or assignment.get("lang", "en")
    if not args.url or not args.out:
        print("grade.py: --url and --out are required", file=sys.stderr)
        return EXIT_USAGE

    if args.submissions:
        if not os.path.isdir(args.submissions):
            print(f"grade.py: {args.submissions} is not a folder", file=sys.stderr)
            return EXIT_USAGE
        students = sorted(d for d in os.listdir(args.submissions)
                          if not d.startswith(".") and
                          os.path.isdir(os.path.join(args.submissions, d)))
        if args.students:
            wanted = set(args.students.split(","))
            students = [s for s in students if s in wanted]
    elif args.students and args.sheets:
        students = sorted(set(s for s in args.students.split(",") if s))
    else:
        print("grade.py: --submissions is required (or --sheets with --students)",
              file=sys.stderr)
        return EXIT_USAGE
    if not students:
        print(f"grade.py: no student folders in {args.submissions}", file=sys.stderr)
        return EXIT_USAGE

    try:
        client = Client(args.url, retries=args.retries, max_wait=args.max_wait,
                        timeout=args.timeout)
    except ServiceError as error:
        print(f"grade.py: {error}", file=sys.stderr)
        return EXIT_USAGE
    os.makedirs(args.out, exist_ok=True)
    try:
        shared = core.shared_problems(client, assignment)
        if not args.submissions:
            for student in students:
                problems, seed = core.student_problems(client, assignment, shared, student)
                student_out = os.path.join(args.out, student)
                os.makedirs(student_out, exist_ok=True)
                sheets.write_sheets(student_out, student, problems, assignment, seed)
            print(f"grade.py: wrote the sheets of {len(students)} students in {args.out}")
            return EXIT_OK
        return grade_class(client, assignment, shared, students, args)
    except ServiceError as error:
        print(f"grade.py: {error}", file=sys.stderr)
        return EXIT_SERVICE
    except core.AssignmentError as error:
        print(f"grade.py: the service refuses a request of the assignment {args.assignment}: "
              f"{error}", file=sys.stderr)
        for pointer, reason in error.errors:
            print(f"  {pointer}: {reason}", file=sys.stderr)
        return EXIT_ASSIGNMENT


def summary_row(student, graded):
    """(the test names, the summary.csv row, the table cells) of a graded student."""
    names = [t["name"].split(":")[0] for t in graded["tests"]]
    row = [student] + [core.fmt(t["score"], 2) for t in graded["tests"]] + \
        [core.fmt(graded["score"], 2), core.fmt(graded["max_score"], 2)]
    cells = [student] + [f"{core.fmt(t['score'], 2)}/{core.fmt(t['max_score'], 2)}"
                         for t in graded["tests"]] + \
        [f"{core.fmt(graded['score'], 2)}/{core.fmt(graded['max_score'], 2)}"]
    return names, row, cells


def grade_many(client, assignment, shared, students, args, on_done, pool=None):
    """Grades `students` args.jobs at a time, calling on_done(student, names, row, cells) as
    each finishes (from the worker threads); raises the first ServiceError or AssignmentError
    after the others stop. Each thread takes a few students at once: their variants come in
    one pipelined batch, then it grades them one after another."""
    failure = []
    size = max(1, min(8, -(-len(students) // args.jobs)))
    groups = [students[i:i + size] for i in range(0, len(students), size)]

    def grade_group(group):
        variants = core.students_problems(client, assignment, shared, group)
        for student, variant in zip(group, variants):
            if failure:
                return
            graded = grade_one(client, assignment, shared, student, args, variant)
            on_done(student, *summary_row(student, graded))

    own_pool = pool is None
    if own_pool:
        pool = concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs)
    try:
        futures = [pool.submit(grade_group, g) for g in groups]
        for future in concurrent.futures.as_completed(futures):
            try:
                future.result()
            except (ServiceError, core.AssignmentError) as error:
                if not failure:
                    failure.append(error)
                    for other in futures:
                        other.cancel()
    finally:
        if own_pool:
            pool.shutdown()
    if failure:
        raise failure[0]


_WORKER = {}


def _worker_init(assignment, shared, args):
    # One thread pool for the process's whole run, so each thread keeps its connection.
    _WORKER.update(assignment=assignment, shared=shared, args=args,
                   client=Client(args.url, retries=args.retries, max_wait=args.max_wait,
                                 timeout=args.timeout),
                   pool=concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs))


def _worker_chunk(students):
    rows = []
    try:
        grade_many(_WORKER["client"], _WORKER["assignment"], _WORKER["shared"], students,
                   _WORKER["args"], lambda *row: rows.append(row), _WORKER["pool"])
    except (ServiceError, core.AssignmentError) as error:
        return rows, (type(error).__name__, str(error), getattr(error, "errors", []))
    return rows, None


def grade_class(client, assignment, shared, students, args):
    done = {}
    summary = []
    lock = threading.Lock()

    def on_done(student, names, row, cells):
        with lock:
            if not summary:
                summary.append(Summary(args.out, ["student"] + names + ["score", "max_score"]))
            summary[0].add(row)
            done[student] = (names, cells)

    try:
        if args.processes <= 1:
            grade_many(client, assignment, shared, students, args, on_done)
        else:
            # Worker processes (fork), each grading chunks of students args.jobs at a time:
            # the client's JSON and base64 work then uses more than one core.
            import multiprocessing
            context = multiprocessing.get_context("fork")
            # Chunks of 8 students a thread: its variants in one batch, little idle tail.
            step = max(1, min(8 * args.jobs, -(-len(students) // args.processes)))
            chunks = [students[i:i + step] for i in range(0, len(students), step)]
            with context.Pool(args.processes, _worker_init, (assignment, shared, args)) as pool:
                for rows, error in pool.imap_unordered(_worker_chunk, chunks):
                    for row in rows:
                        on_done(*row)
                    if error:
                        pool.terminate()
                        kind, message, errors = error
                        if kind == "ServiceError":
                            raise ServiceError(message)
                        raise core.AssignmentError(message, errors)
    except (ServiceError, core.AssignmentError):
        if done:
            print(f"grade.py: graded {len(done)} of {len(students)} students before the error "
                  f"below (their results are written)", file=sys.stderr)
        raise
    finally:
        if summary:
            summary[0].finish()
    if not args.quiet:
        first = done[min(done)][0]
        table = [["student"] + first + ["total"]] + [done[s][1] for s in sorted(done)]
        print_table(table)
    return EXIT_OK


def main(argv=None):
    try:
        return run(argv)
    except KeyboardInterrupt:
        print("grade.py: interrupted", file=sys.stderr)
        return 130
    except Exception as error:  # a bug: one line, no traceback, a status of its own
        print(f"grade.py: unexpected error ({type(error).__name__}: {error}); please report "
              f"it with the command line", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
