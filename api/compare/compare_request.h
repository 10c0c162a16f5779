#pragma once
/// \file
/// POST /v1/compare: renders the reference of a `render` or `fill` request and compares a
/// student's PNG with it (core/compare/image_compare.h).
///
/// Body: `{"kind": "render"|"fill", "request": {...}, "candidate_png_base64": "...",
/// "threshold": 0.02, "fail_percent": 0.5, "hard_fail": 0.5, "aliasing_tolerance": false}`.
/// prepare_compare (api/prepare_by_kind.h) validates all of it before anything runs: the inner
/// request through api::prepare (its errors point under `/request`), the candidate's base64 and PNG
/// header (checked against the limits; no pixel is decoded), and, where the request fixes the
/// canvas, that the candidate has the reference's size. The task decodes the candidate (a corrupt
/// or truncated PNG is its 422), renders the reference and answers compare_result_json().

#include <nlohmann/json.hpp>

#include "api/prepare_by_kind.h"
#include "core/compare/image_compare.h"

namespace shadelab::api {

/// The answer of POST /v1/compare: `{"pass", "max_error", "mean_error", "rmse", "psnr" (null for
/// identical images), "pixels_failed", "percent_failed", "diff_png_base64"}` as the v1 API lists,
/// plus `width`, `height`, `max_error_pixel` ([x, y] of the first largest difference, or null),
/// `pixels_forgiven` (saved by the aliasing tolerance), `hard_failed`, and the options used
/// (`threshold`, `fail_percent`, `hard_fail`, `aliasing_tolerance`).
/// `diff_png_base64` is null when `with_diff` is false (the request's `diff_png` option).
nlohmann::json compare_result_json(const core::CompareResult& result,
                                   const core::CompareOptions& options, bool with_diff = true);

/// When a compare answer carries its diff image: `diff_png` "always" (default), "if_failed",
/// "never".
enum class DiffPng { kAlways, kIfFailed, kNever };

}  // namespace shadelab::api
