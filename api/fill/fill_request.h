#pragma once
/// \file
/// POST /v1/fill: the request JSON (the v1 API) to a core::FillScene, and the Task that runs it.

#include <expected>
#include <nlohmann/json.hpp>

#include "api/limits.h"
#include "api/problem.h"
#include "core/raster/fill_scene.h"

namespace shadelab::api {

/// Validates a fill request and maps it to core values. Every bad field is named by its JSON
/// pointer; 413 when the canvas (width/height, or the uploaded PNG's header), the vertex count,
/// the shape count or the seed count exceeds `limits` (checked before anything is allocated or
/// decoded), else 422. An uploaded `image` is decoded here, so seeds can be checked against it.
/// prepare_fill (api/prepare_by_kind.h) validates the same request without decoding the image:
/// its base64 and PNG header only (check_png_base64); the task decodes it when it runs, and
/// answers a corrupt PNG or a seed on a boundary-colour pixel (422) then.
///
/// Choices where the v1 API is silent: fields that do not apply (connectivity/region in parity
/// mode, seeds/fill_color/boundary_color without an image, shapes/background with one) are
/// validated and ignored, so the example body of the v1 API is accepted as it stands; `algorithm`
/// defaults to "seed" with an image (and "parity" with one is a 422) and to "parity" without;
/// `seeds` is required with an image; a shape's `color` defaults to black; the extra field
/// `seed_method` ("span", the default, or "stack": the lecture's pixel stack) picks the seed
/// fill algorithm, so the two can be compared with `visualize: "order"`.
std::expected<core::FillScene, Problem> parse_fill_request(const nlohmann::json& body,
                                                           const Limits& limits);

}  // namespace shadelab::api
