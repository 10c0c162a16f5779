#include "server/responses.h"

#include "api/operation.h"
#include "server/app_state.h"

namespace shadelab::server {

Response problem_response(const api::Problem& problem) {
    Response res;
    // Statuses outside 400..599 never leave as errors; map them to 500 (a bug, not an input).
    const int status = problem.status >= 400 && problem.status <= 599 ? problem.status : 500;
    res.result(static_cast<unsigned>(status));
    res.set(http::field::content_type, "application/problem+json");
    res.set(http::field::cache_control, "no-store");
    // Details may quote the request (a query parameter's name): never fail on invalid UTF-8.
    res.body() = problem.to_json().dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    return res;
}

Response problem_response(int status, std::string detail) {
    api::Problem p;
    p.status = status;
    p.detail = std::move(detail);
    return problem_response(p);
}

Response json_response(http::status status, const nlohmann::json& body) {
    Response res{status, 11};
    res.set(http::field::content_type, "application/json");
    res.body() = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    return res;
}

void finalize_response(Response& res, unsigned http_version, bool keep_alive, bool head) {
    res.version(http_version);
    res.set(kVersionHeader, api::renderer_version());
    res.keep_alive(keep_alive);
    const auto status = res.result();
    if (status == http::status::no_content || status == http::status::not_modified) {
        // No content, so no Content-Length (RFC 9110 8.6, 15.4.5).
        res.body().clear();
        res.erase(http::field::content_length);
        res.erase(http::field::transfer_encoding);
        return;
    }
    res.prepare_payload();
    // HEAD: the GET's header, Content-Length included, and no content (RFC 9110 9.3.2).
    if (head) res.body().clear();
}

}  // namespace shadelab::server
