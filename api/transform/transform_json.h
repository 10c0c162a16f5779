#pragma once
/// \file
/// JSON for transforms: the transform list of the v1 API (`[{"translate": [x,y,z]}, {"rotate":
/// {"axis": "x"|"y"|"z"|[ax,ay,az], "angle_deg": a, "through": [cx,cy,cz]}}, {"scale": s or
/// [sx,sy,sz]}]`) read into core::TransformStep values. Used by POST /v1/transform and by the
/// renderer for objects' `transform`. Degrees become radians here and nowhere else.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "api/json_reader.h"
#include "core/transform/transform_step.h"

namespace shadelab::api {

/// Longest transform list accepted (per list), so that a request cannot ask for unbounded work.
inline constexpr std::size_t kMaxTransformSteps = 256;
/// Largest |angle_deg| accepted: beyond it, degrees → radians loses the precision of the result.
inline constexpr double kMaxAngleDeg = 1e6;

/// Reads a rotation object `{"axis", "angle_deg", "through"?}` at `pointer`. `axis` is "x", "y",
/// "z" or a non-zero [ax, ay, az] (normalized when the matrix is built); `angle_deg` is required.
/// Every bad field is added to `errors` with its pointer; returns nullopt if any was bad.
std::optional<core::Rotate> read_rotation(const json& value, const std::string& pointer,
                                          Errors& errors);

/// Reads one step: an object with exactly one of the keys "translate", "rotate", "scale".
std::optional<core::TransformStep> read_transform_step(const json& value,
                                                       const std::string& pointer, Errors& errors);

/// Reads a transform list (a JSON array of steps, at most kMaxTransformSteps; over that is a 413)
/// at `pointer` (e.g. "/objects/2/transform"). The steps act in list order, first element first.
/// Returns nullopt if any element was bad (all bad elements are reported).
std::optional<std::vector<core::TransformStep>> read_transform_list(const json& value,
                                                                    const std::string& pointer,
                                                                    Errors& errors);

}  // namespace shadelab::api
