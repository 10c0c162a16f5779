#include "api/problem.h"

namespace shadelab::api {

namespace {
/// The reason phrase of `status` (RFC 9110 section 15), so that every problem has a title.
std::string title_for(int status) {
    switch (status) {
        case 400: return "Malformed request";
        case 401: return "Unauthorized";
        case 402: return "Payment required";
        case 403: return "Forbidden";
        case 404: return "Not found";
        case 405: return "Method not allowed";
        case 406: return "Not acceptable";
        case 407: return "Proxy authentication required";
        case 408: return "Request timeout";
        case 409: return "Conflict";
        case 410: return "Gone";
        case 411: return "Length required";
        case 412: return "Precondition failed";
        case 413: return "Payload too large";
        case 414: return "URI too long";
        case 415: return "Unsupported media type";
        case 416: return "Range not satisfiable";
        case 417: return "Expectation failed";
        case 421: return "Misdirected request";
        case 422: return "Invalid request";
        case 426: return "Upgrade required";
        case 428: return "Precondition required";
        case 429: return "Too many requests";
        case 431: return "Request header fields too large";
        case 500: return "Internal error";
        case 501: return "Not implemented";
        case 502: return "Bad gateway";
        case 503: return "Service unavailable";
        case 504: return "Deadline exceeded";
        case 505: return "HTTP version not supported";
        default: return status >= 500 ? "Server error" : "Client error";
    }
}
}  // namespace

nlohmann::json Problem::to_json() const {
    nlohmann::json errs = nlohmann::json::array();
    for (const auto& e : errors) errs.push_back({{"pointer", e.pointer}, {"message", e.message}});
    return {{"type", type},
            {"title", title.empty() ? title_for(status) : title},
            {"status", status},
            {"detail", detail},
            {"errors", std::move(errs)}};
}

Problem bad_request(std::string detail, std::string pointer) {
    Problem p{400, "", std::move(detail), {}};
    if (!pointer.empty() || p.detail.empty()) p.errors.push_back({pointer, p.detail});
    return p;
}

Problem too_large(std::string detail, std::string pointer) {
    Problem p{413, "", detail, {}};
    p.errors.push_back({std::move(pointer), std::move(detail)});
    return p;
}

Problem invalid_field(std::string pointer, std::string message) {
    Problem p{422, "", message, {}};
    p.errors.push_back({std::move(pointer), std::move(message)});
    return p;
}

std::string pointer_token(std::string_view key) {
    std::string out;
    out.reserve(key.size());
    for (char c : key) {
        if (c == '~') out += "~0";
        else if (c == '/') out += "~1";
        else out += c;
    }
    return out;
}

std::string pointer_join(std::string_view base, std::string_view key) {
    std::string out(base);
    out += '/';
    out += pointer_token(key);
    return out;
}

std::string pointer_join(std::string_view base, std::size_t index) {
    std::string out(base);
    out += '/';
    out += std::to_string(index);
    return out;
}

}  // namespace shadelab::api
