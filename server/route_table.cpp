#include "server/route_table.h"

#include "server/http_text.h"
#include "server/job_routes.h"
#include "server/playground_routes.h"
#include "server/service_routes.h"
#include "server/work_routes.h"

namespace shadelab::server {

namespace {

/// The route patterns split into segments once (matching runs on every request).
const std::vector<std::vector<std::string_view>>& table_segments() {
    static const std::vector<std::vector<std::string_view>> kSegments = [] {
        std::vector<std::vector<std::string_view>> out;
        for (const auto& e : route_table()) out.push_back(split(e.pattern, '/'));
        return out;
    }();
    return kSegments;
}

/// Matches the segments of a path against a pattern's; `{id}` matches one non-empty segment, a
/// final `{path}` one or more non-empty segments (their text, joined by '/', goes to `id`).
bool match(const std::vector<std::string_view>& pattern,
           const std::vector<std::string_view>& path, std::string& id) {
    if (!pattern.empty() && pattern.back() == "{path}") {
        const std::size_t fixed = pattern.size() - 1;
        if (path.size() <= fixed) return false;
        for (std::size_t i = 0; i < fixed; ++i)
            if (pattern[i] != path[i]) return false;
        std::string rest;
        for (std::size_t i = fixed; i < path.size(); ++i) {
            if (path[i].empty()) return false;
            if (i > fixed) rest += '/';
            rest += path[i];
        }
        id = std::move(rest);
        return true;
    }
    if (pattern.size() != path.size()) return false;
    for (std::size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] == "{id}") {
            if (path[i].empty()) return false;
            id = std::string(path[i]);
        } else if (pattern[i] != path[i]) {
            return false;
        }
    }
    return true;
}

}  // namespace

const std::vector<Route>& route_table() {
    using enum http::verb;
    static const std::vector<Route> kTable = {
        {get, "/", serve_index},
        {get, "/static/{path}", serve_static},
        {get, "/healthz", serve_healthz},
        {get, "/readyz", serve_readyz},
        {get, "/metrics", serve_metrics},
        {get, "/openapi.json", serve_openapi},
        {get, "/version", serve_version},
        {post, "/v1/render", run_render},
        {post, "/v1/fill", run_fill},
        {get, "/v1/render.png", run_render_png},
        {get, "/v1/fill.png", run_fill_png},
        {post, "/v1/transform", run_transform},
        {post, "/v1/check", run_check},
        {post, "/v1/compare", run_compare},
        {get, "/v1/problems/rotation", serve_rotation_problems},
        {post, "/v1/jobs", submit_job},
        {get, "/v1/jobs/{id}", job_status},
        {delete_, "/v1/jobs/{id}", job_delete},
        {get, "/v1/jobs/{id}/result", job_result},
        {post, "/v1/jobs/{id}/cancel", job_cancel},
    };
    return kTable;
}

RouteMatch match_route(http::verb method, std::string_view path) {
    RouteMatch m;
    const auto segments = split(path, '/');
    const auto& table = route_table();
    const auto& patterns = table_segments();
    // HEAD is served by every GET route (RFC 9110 9.3.2): the session drops the content.
    const http::verb wanted = method == http::verb::head ? http::verb::get : method;
    for (std::size_t r = 0; r < table.size(); ++r) {
        std::string id;
        if (!match(patterns[r], segments, id)) continue;
        if (table[r].method == wanted) {
            m.route = &table[r];
            m.id = std::move(id);
            return m;
        }
        if (!m.allow.empty()) m.allow += ", ";
        m.allow += std::string(http::to_string(table[r].method));
        if (table[r].method == http::verb::get) m.allow += ", HEAD";
        m.path_pattern = std::string(table[r].pattern);
    }
    return m;
}

}  // namespace shadelab::server
