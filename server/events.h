#pragma once
/// \file
/// The service's event lines on stdout, one JSON object a line, for the scripts and operators
/// that run it: `listening` (first, with the port), `redis_down` and `redis_up` (with --redis,
/// when the replica loses and regains Redis), `stopped` (last). The access log's lines come
/// between them on the same stream.

#include <nlohmann/json.hpp>

namespace shadelab::server {

/// Writes `line` and a newline to stdout in one call and flushes it. stdio locks the stream for
/// every call, and the access log writes whole lines too (one call per batch), so lines of the
/// two never interleave. Thread-safe.
void print_event(const nlohmann::ordered_json& line);

}  // namespace shadelab::server
