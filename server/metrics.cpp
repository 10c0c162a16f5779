#include "server/metrics.h"

#include <cstdio>

namespace shadelab::server {

namespace {

std::string number(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

}  // namespace

void Metrics::observe_request(const std::string& route, const std::string& method, int status,
                              double seconds) {
    std::lock_guard lock(mutex_);
    ++requests_[{route, method, status}];
    Histogram& h = latency_[route];
    for (std::size_t i = 0; i < kBuckets.size(); ++i)
        if (seconds <= kBuckets[i]) ++h.counts[i];
    ++h.count;
    h.sum += seconds;
}

void Metrics::observe_work(const std::string& kind, std::int64_t pixels) {
    std::lock_guard lock(mutex_);
    ++runs_[kind];
    if (pixels > 0) pixels_ += static_cast<std::uint64_t>(pixels);
}

std::string Metrics::render() const {
    std::lock_guard lock(mutex_);
    std::string out;
    out += "# HELP shadelab_http_requests_total HTTP requests answered, by route, method and "
           "status.\n# TYPE shadelab_http_requests_total counter\n";
    for (const auto& [key, n] : requests_) {
        const auto& [route, method, status] = key;
        out += "shadelab_http_requests_total{route=\"" + route + "\",method=\"" + method +
               "\",status=\"" + std::to_string(status) + "\"} " + std::to_string(n) + "\n";
    }
    out += "# HELP shadelab_http_request_duration_seconds Time from a complete request to its "
           "response, by route.\n# TYPE shadelab_http_request_duration_seconds histogram\n";
    for (const auto& [route, h] : latency_) {
        const std::string label = "route=\"" + route + "\"";
        for (std::size_t i = 0; i < kBuckets.size(); ++i)
            out += "shadelab_http_request_duration_seconds_bucket{" + label + ",le=\"" +
                   number(kBuckets[i]) + "\"} " + std::to_string(h.counts[i]) + "\n";
        out += "shadelab_http_request_duration_seconds_bucket{" + label + ",le=\"+Inf\"} " +
               std::to_string(h.count) + "\n";
        out += "shadelab_http_request_duration_seconds_sum{" + label + "} " + number(h.sum) + "\n";
        out += "shadelab_http_request_duration_seconds_count{" + label + "} " +
               std::to_string(h.count) + "\n";
    }
    out += "# HELP shadelab_runs_total Successful runs, by kind (renders, fills, ...).\n"
           "# TYPE shadelab_runs_total counter\n";
    for (const char* kind : {"render", "fill", "transform", "check", "compare"}) {
        auto it = runs_.find(kind);
        out += std::string("shadelab_runs_total{kind=\"") + kind + "\"} " +
               std::to_string(it == runs_.end() ? 0 : it->second) + "\n";
    }
    out += "# HELP shadelab_renders_total Successful renders.\n"
           "# TYPE shadelab_renders_total counter\n";
    auto renders = runs_.find("render");
    out += "shadelab_renders_total " +
           std::to_string(renders == runs_.end() ? 0 : renders->second) + "\n";
    out += "# HELP shadelab_pixels_total Canvas pixels of successful renders and fills.\n"
           "# TYPE shadelab_pixels_total counter\n";
    out += "shadelab_pixels_total " + std::to_string(pixels_) + "\n";
    return out;
}

}  // namespace shadelab::server
