#pragma once
/// \file
/// Strict JSON parsing of request bodies: RFC 8259 text, UTF-8 validated, duplicate keys and
/// nesting deeper than a limit rejected *while parsing* (before a deep tree is built).

#include <expected>
#include <string_view>

#include <nlohmann/json.hpp>

#include "api/problem.h"

namespace shadelab::api {

/// The top-level value is nesting level 1 (the v1 API); 64 levels are allowed by default.
inline constexpr int kMaxJsonDepth = 64;

/// Parses `text`. Errors are 400 problems: syntax (with the byte offset), invalid UTF-8, a
/// duplicate key (its pointer), nesting over `max_depth`, numbers out of double's range.
std::expected<nlohmann::json, Problem> parse_json_strict(std::string_view text,
                                                         int max_depth = kMaxJsonDepth);

}  // namespace shadelab::api
