#!/bin/sh
# PrairieLearn external grader entry point (info.json externalGradingOptions.entrypoint): grades
# /grade/student with the shadelab service and writes /grade/results/results.json.
# GRADE_ROOT moves the root elsewhere (the tests run it in a temporary folder).
here=$(dirname "$0")
cd "$here" && exec python3 -m grading.prairielearn --root "${GRADE_ROOT:-/grade}"
