#pragma once
/// \file
/// The JSON representation of an image result, `{"png_base64", "width", "height", "stats"}`,
/// which image routes answer for `Accept: application/json` and the CLI writes with `--json`,
/// and the entity tag that tells it apart from the PNG it wraps.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace shadelab::api {

/// The envelope as compact JSON text: the PNG bytes base64-encoded (RFC 4648, padded), the
/// image's size in pixels and its `stats` object.
std::string image_envelope(std::span<const std::uint8_t> png, int width, int height,
                           const nlohmann::json& stats);

/// The entity tag of the envelope of the PNG tagged `png_etag` (a quoted tag, `"..."`): another
/// representation, so another tag (RFC 9110 8.8.3); the same hash with a `-json` suffix, and
/// weak (`W/"...-json"`), because the envelope's stats (time_ms) change between runs of the same
/// request: its bytes are equivalent, not identical.
std::string image_envelope_etag(std::string_view png_etag);

}  // namespace shadelab::api
