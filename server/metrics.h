#pragma once
/// \file
/// Counters and histograms for GET /metrics, written in the Prometheus text exposition format
/// (version 0.0.4): requests by route, method and status, a latency histogram per route, work
/// done (renders, fills, pixels). Gauges (queue depth, jobs by state) are sampled at scrape time
/// by the caller.

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

namespace shadelab::server {

class Metrics {
public:
    /// Upper bounds of the latency buckets, seconds (+Inf is implicit).
    static constexpr std::array<double, 12> kBuckets = {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025,
                                                        0.05,   0.1,   0.25,   0.5,   1.0,  5.0};

    /// One answered request. `route` is the route pattern ("/v1/jobs/{id}") or "unmatched", so
    /// that hostile paths cannot grow the label set.
    void observe_request(const std::string& route, const std::string& method, int status,
                         double seconds);
    /// One successful run of `kind` ("render", "fill", ...) over `pixels` canvas pixels.
    void observe_work(const std::string& kind, std::int64_t pixels);

    /// The text of all counters and histograms (no trailing gauges).
    [[nodiscard]] std::string render() const;

private:
    struct Histogram {
        std::array<std::uint64_t, kBuckets.size()> counts{};
        std::uint64_t count = 0;
        double sum = 0.0;
    };
    mutable std::mutex mutex_;
    std::map<std::tuple<std::string, std::string, int>, std::uint64_t> requests_;
    std::map<std::string, Histogram> latency_;
    std::map<std::string, std::uint64_t> runs_;
    std::uint64_t pixels_ = 0;
};

}  // namespace shadelab::server
