#include "server/service_routes.h"

#include <map>
#include <string>

#include "api/operation.h"
#include "api/transform/problems.h"
#include "server/exchange.h"
#include "server/gauges.h"
#include "server/openapi_document.h"
#include "server/responses.h"

namespace shadelab::server {

void serve_healthz(Exchange& ex, std::string_view) {
    ex.answer(json_response(http::status::ok, {{"status", "ok"}}));
}

void serve_readyz(Exchange& ex, std::string_view) {
    AppState& app = ex.app();
    if (app.draining)
        return ex.answer(with_retry_after(
            problem_response(503, "the server is draining: it finishes its work and exits"),
            kRetryAfterDraining));
    if (app.queue.full())
        return ex.answer(with_retry_after(problem_response(503, "the work queue is full"),
                                          kRetryAfterBusy));
    if (!app.jobs->ready())
        return ex.answer(with_retry_after(problem_response(503, app.jobs->not_ready_reason()),
                                          kRetryAfterBusy));
    ex.answer(json_response(http::status::ok, {{"status", "ready"}}));
}

void serve_metrics(Exchange& ex, std::string_view) {
    Response res{http::status::ok, 11};
    res.set(http::field::content_type, "text/plain; version=0.0.4; charset=utf-8");
    res.body() = ex.app().metrics.render() + gauges_text(ex.app());
    ex.answer(std::move(res));
}

void serve_openapi(Exchange& ex, std::string_view) {
    Response res{http::status::ok, 11};
    res.set(http::field::content_type, "application/json");
    res.body() = std::string(openapi_document());
    ex.answer(std::move(res));
}

void serve_version(Exchange& ex, std::string_view) {
    ex.answer(json_response(http::status::ok,
                            {{"service", "shadelab"},
                             {"version", std::string(api::renderer_version())},
                             {"renderer_version", std::string(api::renderer_version())},
                             {"api_version", "v1"}}));
}

void serve_rotation_problems(Exchange& ex, std::string_view query) {
    std::map<std::string, std::string> params;
    std::string bad;
    if (!parse_query(query, params, bad))
        return ex.answer(problem_response(api::bad_request(bad)));
    auto result = api::rotation_problems(params, ex.app().config.limits);
    if (!result) return ex.answer(problem_response(result.error()));
    ex.answer(json_response(http::status::ok, *result));
}

}  // namespace shadelab::server
