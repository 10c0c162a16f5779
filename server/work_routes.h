#pragma once
/// \file
/// The synchronous work routes: POST /v1/render, /v1/fill, /v1/transform, /v1/check,
/// /v1/compare. Each validates the request on the I/O thread, queues the work and answers from
/// the worker when it is done (the same bounded queue as the jobs).

#include <string_view>

namespace shadelab::server {

class Exchange;

void run_render(Exchange& ex, std::string_view query);     ///< POST /v1/render
void run_fill(Exchange& ex, std::string_view query);       ///< POST /v1/fill
void run_transform(Exchange& ex, std::string_view query);  ///< POST /v1/transform
void run_check(Exchange& ex, std::string_view query);      ///< POST /v1/check
void run_compare(Exchange& ex, std::string_view query);    ///< POST /v1/compare

}  // namespace shadelab::server
