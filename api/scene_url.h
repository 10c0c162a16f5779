#pragma once
/// \file
/// The `scene` query parameter of GET /v1/render.png and GET /v1/fill.png (the scheme Kroki uses
/// for diagram URLs): the JSON body of the POST, compressed with deflate and written in base64url.
///
/// - Alphabet: base64url (RFC 4648 section 5: A-Z a-z 0-9 '-' '_'); '=' padding is optional, but
///   when given it must be complete (the length a multiple of 4). Anything else is a 422.
/// - Compression: a zlib stream (RFC 1950, what Kroki, Python's zlib.compress, pako.deflate and
///   the browser's CompressionStream("deflate") write) or a raw deflate stream (RFC 1951,
///   CompressionStream("deflate-raw"), pako.deflateRaw). The stream is read as zlib when its first
///   two bytes are a valid zlib header (compression method 8, window <= 32 KiB, header check),
///   as raw deflate otherwise; a zlib stream that needs a preset dictionary is a 422. A raw stream that starts with its final
///   block (every compressor's output for a small body) never looks like a zlib header.
/// - The whole stream must be there (truncated: 422), its Adler-32 must match (zlib), and nothing
///   may follow it (422).
/// - The inflated text may not pass `max_bytes` (the server's body limit): 413, detected while
///   inflating, before more than max_bytes + 1 bytes are held.

#include <cstddef>
#include <expected>
#include <string>
#include <string_view>

#include "api/problem.h"

namespace shadelab::api {

/// The JSON pointer the problems of the parameter carry (query parameters are named as fields).
inline constexpr std::string_view kScenePointer = "/scene";

/// The inflated body text of `encoded` (already percent-decoded), or a 422/413 problem pointing
/// at /scene.
std::expected<std::string, Problem> decode_scene(std::string_view encoded, std::size_t max_bytes);

/// `text` compressed as a zlib stream (level 9) in unpadded base64url: what decode_scene reads.
std::string encode_scene(std::string_view text);

}  // namespace shadelab::api
