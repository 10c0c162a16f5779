#pragma once
/// \file
/// Building responses: problem+json errors (RFC 9457), JSON documents, and the headers every
/// response carries.

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "api/problem.h"
#include "server/beast.h"

namespace shadelab::server {

/// `application/problem+json` with `problem.status`.
Response problem_response(const api::Problem& problem);
/// A problem of `status` with one detail sentence (no field errors).
Response problem_response(int status, std::string detail);
/// `application/json` with `status`.
Response json_response(http::status status, const nlohmann::json& body);
/// Sets Content-Length (prepare_payload; none on 204 and 304), the version header and
/// Connection per `keep_alive`. For a HEAD request (`head`) the body is dropped after its length
/// is set, so that the header is the GET's.
void finalize_response(Response& res, unsigned http_version, bool keep_alive, bool head = false);

}  // namespace shadelab::server
