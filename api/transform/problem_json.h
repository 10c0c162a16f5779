#pragma once
/// \file
/// POST /v1/transform in JSON: a request (`point` + `rotation`, or `transforms`, with `convention`
/// and `handedness`) read into a core::TransformProblem, and a core::Solution written as the
/// answer of the v1 API (`steps` with labels, matrices, exact forms and LaTeX; the composite;
/// `column_major`; the point). Also the text forms used by the problem sets (labels, numbers).

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "api/json_reader.h"
#include "api/json_writer.h"
#include "core/transform/solution.h"

namespace shadelab::api {

/// Most problems in one `problems` batch (over it is a 413).
inline constexpr std::size_t kMaxBatchProblems = 1000;
/// Most transform steps over a whole batch (over it is a 413), so a batch is bounded work.
inline constexpr std::size_t kMaxBatchSteps = 10000;

/// Reads one problem (not a batch) at `pointer`. `defaults` supplies convention and handedness
/// when the object does not give them (a batch's top-level values). Keys: `point` ([x,y,z],
/// optional), exactly one of `rotation` (see read_rotation) and `transforms` (see
/// read_transform_list), `convention` ("column" | "row"), `handedness` ("right" | "left").
/// A `problems` key here is an error (batches do not nest).
std::optional<core::TransformProblem> read_transform_problem(
    const json& value, const std::string& pointer, Errors& errors,
    const core::TransformProblem& defaults = {});

/// The answer object of one solved problem:
/// `{"convention","handedness","steps":[{"label","matrix","exact","latex"}],"matrix","exact",
/// "latex","column_major","point","point_exact"}`; `exact`/`point_exact` are null where no exact
/// form exists, `point`/`point_exact` null when the problem has no point.
/// Written straight as text (see json_writer.h): this answer is the bulk of /v1/transform.
void write_solution(JsonWriter& writer, const core::TransformProblem& problem,
                    const core::Solution& solution);

/// The label of an elementary step: "T(-5,-5,-5)", "R_x(60)", "R_(0,3,4)(60)", "S(2,2,2)".
std::string step_label(const core::TransformStep& step);

/// The shortest decimal that reads back as `x` ("5", "-0.5", "1e+20"); -0 prints as "0".
std::string format_number(double x);

/// The angle in degrees for labels and texts: an exact multiple of 15° prints as an integer,
/// anything else with 12 significant digits.
std::string format_degrees(double angle_rad);

}  // namespace shadelab::api
