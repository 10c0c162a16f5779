#include "server/http_text.h"

#include <cctype>
#include <charconv>

namespace shadelab::server {

namespace {

int hex_value(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

bool percent_decode(std::string_view in, std::string& out) {
    out.clear();
    for (std::size_t i = 0; i < in.size(); ++i) {
        if (in[i] == '+') {
            out += ' ';
        } else if (in[i] == '%') {
            if (i + 2 >= in.size()) return false;
            const int hi = hex_value(in[i + 1]), lo = hex_value(in[i + 2]);
            if (hi < 0 || lo < 0) return false;
            out += static_cast<char>(hi * 16 + lo);
            i += 2;
        } else {
            out += in[i];
        }
    }
    return true;
}

}  // namespace

std::string ascii_lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

std::string_view trim_ows(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
}

std::vector<std::string_view> split(std::string_view s, char sep) {
    std::vector<std::string_view> parts;
    std::size_t start = 0;
    for (;;) {
        const std::size_t end = s.find(sep, start);
        parts.push_back(s.substr(start, end == std::string_view::npos ? end : end - start));
        if (end == std::string_view::npos) return parts;
        start = end + 1;
    }
}

bool parse_query(std::string_view query, std::map<std::string, std::string>& out,
                 std::string& bad) {
    out.clear();
    if (query.empty()) return true;
    for (std::string_view part : split(query, '&')) {
        if (part.empty()) continue;
        const std::size_t eq = part.find('=');
        std::string name, value;
        if (!percent_decode(part.substr(0, eq), name) ||
            (eq != std::string_view::npos && !percent_decode(part.substr(eq + 1), value))) {
            bad = "malformed percent-encoding in the query string";
            return false;
        }
        if (out.contains(name)) {
            bad = "query parameter '" + name + "' given more than once";
            return false;
        }
        out.emplace(std::move(name), std::move(value));
    }
    return true;
}

ImageFormat negotiate_image(std::string_view accept) {
    accept = trim_ows(accept);
    if (accept.empty()) return ImageFormat::kPng;
    // The q of the most specific range matching each type (RFC 9110 12.5.1).
    double q_png = -1, q_json = -1;
    int spec_png = -1, spec_json = -1;
    for (std::string_view range : split(accept, ',')) {
        const auto params = split(range, ';');
        const std::string type = ascii_lower(trim_ows(params[0]));
        double q = 1.0;
        for (std::size_t i = 1; i < params.size(); ++i) {
            const std::string p = ascii_lower(trim_ows(params[i]));
            if (p.rfind("q=", 0) == 0) {
                const std::string v = p.substr(2);
                double parsed = 0;
                const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), parsed);
                q = (ec == std::errc{} && end == v.data() + v.size() && parsed >= 0 && parsed <= 1)
                        ? parsed
                        : 0.0;
            }
        }
        auto consider = [&](std::string_view full, std::string_view family, double& best,
                            int& spec) {
            int s = -1;
            if (type == full) s = 2;
            else if (type == family) s = 1;
            else if (type == "*/*") s = 0;
            if (s > spec) {
                spec = s;
                best = q;
            }
        };
        consider("image/png", "image/*", q_png, spec_png);
        consider("application/json", "application/*", q_json, spec_json);
    }
    if (q_png <= 0 && q_json <= 0) return ImageFormat::kNone;
    return q_json > q_png ? ImageFormat::kJson : ImageFormat::kPng;
}

bool is_json_content_type(std::string_view content_type) {
    const auto params = split(content_type, ';');
    if (ascii_lower(trim_ows(params[0])) != "application/json") return false;
    for (std::size_t i = 1; i < params.size(); ++i) {
        const std::string p = ascii_lower(trim_ows(params[i]));
        if (p.rfind("charset=", 0) == 0) {
            std::string v = p.substr(8);
            if (v.size() >= 2 && v.front() == '"' && v.back() == '"') v = v.substr(1, v.size() - 2);
            if (v != "utf-8" && v != "utf8") return false;
        }
    }
    return true;
}

bool if_none_match(std::string_view header, std::string_view etag) {
    auto opaque = [](std::string_view t) {
        t = trim_ows(t);
        if (t.rfind("W/", 0) == 0) t.remove_prefix(2);
        return t;
    };
    for (std::string_view candidate : split(header, ',')) {
        const auto c = trim_ows(candidate);
        if (c == "*" || opaque(c) == opaque(etag)) return true;
    }
    return false;
}

}  // namespace shadelab::server
