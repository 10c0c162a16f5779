#pragma once
/// \file
/// The synchronous work routes: POST /v1/render, /v1/fill, /v1/transform, /v1/check,
/// /v1/compare. Each validates the request on the I/O thread, queues the work and answers from
/// the worker when it is done (the same bounded queue as the jobs).

#include <string_view>

#include <nlohmann/json.hpp>

#include "api/operation.h"
#include "api/png_codec.h"
#include "server/http_text.h"

namespace shadelab::server {

class Exchange;

/// Prepares `body` as a request of `kind` and runs it through the queue, answering from the
/// worker (the second half of every work route, after its checks). `immutable` is for the GET
/// image routes: a matching If-None-Match is a 304 at once, and an image answer carries
/// `Cache-Control: public, max-age=31536000, immutable`.
/// A body larger than kKeysOnIoThreadMaxBody (an uploaded PNG) has its ETag and cache keys
/// (hashes of its canonical text) computed on the worker, not on the I/O thread.
void submit_work(Exchange& ex, api::Kind kind, nlohmann::json body, const api::PngOptions& png,
                 ImageFormat format, bool immutable);

/// Bodies up to this many bytes have their ETag and cache keys computed on the I/O thread (a
/// hash of a few KiB: microseconds), so that a hit in the process's cache skips the queue.
inline constexpr std::size_t kKeysOnIoThreadMaxBody = 64 << 10;

void run_render(Exchange& ex, std::string_view query);     ///< POST /v1/render
void run_fill(Exchange& ex, std::string_view query);       ///< POST /v1/fill
void run_transform(Exchange& ex, std::string_view query);  ///< POST /v1/transform
void run_check(Exchange& ex, std::string_view query);      ///< POST /v1/check
void run_compare(Exchange& ex, std::string_view query);    ///< POST /v1/compare

}  // namespace shadelab::server
