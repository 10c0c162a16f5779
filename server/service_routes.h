#pragma once
/// \file
/// The routes that answer on the I/O thread from the process's own state: liveness and
/// readiness, metrics, the OpenAPI document, the version, the rotation problem sets. (Route
/// table: route_table.cpp; the page: playground_routes.h.)

#include <string_view>

namespace shadelab::server {

class Exchange;

void serve_healthz(Exchange& ex, std::string_view query);            ///< GET /healthz
void serve_readyz(Exchange& ex, std::string_view query);             ///< GET /readyz
void serve_metrics(Exchange& ex, std::string_view query);            ///< GET /metrics
void serve_openapi(Exchange& ex, std::string_view query);            ///< GET /openapi.json
void serve_version(Exchange& ex, std::string_view query);            ///< GET /version
void serve_rotation_problems(Exchange& ex, std::string_view query);  ///< GET /v1/problems/rotation

}  // namespace shadelab::server
