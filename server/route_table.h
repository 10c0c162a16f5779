#pragma once
/// \file
/// The route table: every (method, path pattern) the service answers and the handler that
/// answers it, and the matching of a request path against it. To add a route, add a row here
/// (and its operation to openapi.json; a test holds the two to each other).

#include <string>
#include <string_view>
#include <vector>

#include "server/beast.h"

namespace shadelab::server {

class Exchange;

/// Answers one request; `query` is the raw text after '?' (empty without one).
using RouteHandler = void (*)(Exchange& ex, std::string_view query);

struct Route {
    http::verb method;
    std::string_view pattern;  ///< "/v1/jobs/{id}": `{id}` matches one non-empty segment; a final
                               ///< `{path}` one or more ("/static/{path}")
    RouteHandler handler;
};

/// Every route, in matching order.
const std::vector<Route>& route_table();

/// What the table says about a path and a method.
struct RouteMatch {
    const Route* route = nullptr;  ///< the route of this path and method; null if none
    std::string id;                ///< the `{id}` segment when the route has one
    /// When the path exists but not for this method: the methods it takes ("GET, DELETE"), for
    /// the 405's Allow header, and the pattern of the path, for the metrics label.
    std::string allow;
    std::string path_pattern;
};

/// Matches `path` (no query) and `method` against the table. HEAD matches the GET route of the
/// path (every GET route takes HEAD; `allow` lists it after GET).
RouteMatch match_route(http::verb method, std::string_view path);

}  // namespace shadelab::server
