#pragma once
/// \file
/// The routes of API.md: matching a method and path, the checks every route makes (content
/// type, Accept, query), and the handlers. A handler either answers at once (on the I/O thread)
/// or submits work to the queue and answers from the worker when it is done.

#include <functional>
#include <map>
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

/// Percent-decodes a query string ("a=1&b=x%20y", '+' is a space) into name -> value. False on a
/// malformed escape or a repeated name (`bad` says which).
bool parse_query(std::string_view query, std::map<std::string, std::string>& out,
                 std::string& bad);

/// Which representation of an image the `Accept` header asks for.
enum class ImageFormat { kPng, kJson, kNone };
ImageFormat negotiate_image(std::string_view accept);

/// True for `application/json` with any parameters (a charset, if given, must be UTF-8).
bool is_json_content_type(std::string_view content_type);

/// True when an `If-None-Match` value matches the strong `etag` (weak comparison, RFC 9110).
bool if_none_match(std::string_view header, std::string_view etag);

}  // namespace shadelab::server
