#pragma once
/// \file
/// The HTTP text the router reads: query strings (percent-decoding), `Accept` negotiation for
/// images, `Content-Type` of JSON bodies and `If-None-Match` lists (RFC 9110). Pure functions of
/// their text, no state.

#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace shadelab::server {

/// ASCII lower case of `s`.
std::string ascii_lower(std::string_view s);
/// `s` without leading and trailing spaces and tabs (HTTP's OWS).
std::string_view trim_ows(std::string_view s);
/// `s` cut at every `sep` (an empty `s` is one empty part).
std::vector<std::string_view> split(std::string_view s, char sep);

/// Percent-decodes a query string ("a=1&b=x%20y", '+' is a space) into name -> value. False on a
/// malformed escape or a repeated name (`bad` says which).
bool parse_query(std::string_view query, std::map<std::string, std::string>& out,
                 std::string& bad);

/// Which representation of an image the `Accept` header asks for.
enum class ImageFormat { kPng, kJson, kNone };
ImageFormat negotiate_image(std::string_view accept);

/// True for `application/json` with any parameters (a charset, if given, must be UTF-8).
bool is_json_content_type(std::string_view content_type);

/// True when an `If-None-Match` value matches the strong `etag` (weak comparison, RFC 9110).
bool if_none_match(std::string_view header, std::string_view etag);

}  // namespace shadelab::server
