#pragma once
/// \file
/// The router: matches a request against the route table (route_table.h) and hands it to the
/// route's handler as an Exchange (exchange.h), or answers 400 / 404 / 405 itself. A handler
/// either answers at once (on the I/O thread) or submits work to the queue and answers from the
/// worker when it is done. The handlers: service_routes.h, work_routes.h, job_routes.h.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "server/app_state.h"
#include "server/beast.h"

namespace shadelab::server {

/// One entry of the route table (GET /openapi.json documents exactly these; a test holds both
/// to each other).
struct RouteInfo {
    http::verb method;
    std::string_view pattern;  ///< "/v1/jobs/{id}"
};

/// What a handler answers, with what the access log and the metrics need to know.
struct Answer {
    Response response;
    std::string route = "unmatched";  ///< the pattern that matched, for metrics labels
    std::string job_id;               ///< the job a jobs route touched, for the access log
};

/// Called exactly once per request, possibly from a worker thread.
using Reply = std::function<void(Answer)>;

class Router {
public:
    explicit Router(AppState& app) : app_(app) {}

    /// Answers `req` through `reply`.
    void handle(Request&& req, Reply reply);

    /// Every (method, pattern) the router serves.
    static const std::vector<RouteInfo>& routes();

private:
    AppState& app_;
};

}  // namespace shadelab::server
