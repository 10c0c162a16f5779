#include "server/router.h"

#include "server/exchange.h"
#include "server/responses.h"
#include "server/route_table.h"

namespace shadelab::server {

const std::vector<RouteInfo>& Router::routes() {
    static const std::vector<RouteInfo> kRoutes = [] {
        std::vector<RouteInfo> out;
        for (const auto& e : route_table()) out.push_back({e.method, e.pattern});
        return out;
    }();
    return kRoutes;
}

void Router::handle(Request&& req, Reply reply) {
    const std::string_view target = req.target();
    // Origin-form only ("/path?query"); absolute-form and "*" are not for an origin server.
    if (target.empty() || target.front() != '/') {
        reply(Answer{problem_response(400, "the request target must be a path starting with /"),
                     "unmatched", ""});
        return;
    }
    const std::size_t q = target.find('?');
    const std::string_view path = target.substr(0, q);
    const std::string query(q == std::string_view::npos ? std::string_view{} : target.substr(q + 1));

    RouteMatch m = match_route(req.method(), path);
    if (m.route) {
        Exchange ex(app_, std::move(req), std::move(reply), std::string(m.route->pattern),
                    std::move(m.id));
        m.route->handler(ex, query);
        return;
    }
    if (!m.allow.empty()) {
        Response res = problem_response(405, "this path does not take " +
                                                 std::string(req.method_string()));
        res.set(http::field::allow, m.allow);
        reply(Answer{std::move(res), m.path_pattern, ""});
        return;
    }
    reply(Answer{problem_response(404, "no such route; see /openapi.json"), "unmatched", ""});
}

}  // namespace shadelab::server
