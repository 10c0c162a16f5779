#pragma once
/// \file
/// The result cache. Answers are deterministic and an image's ETag is a hash of the canonical
/// request and the renderer version (api::etag_for), so identical requests share one run: an
/// in-process LRU bounded in bytes, and, with Redis, a fleet-wide tier that every replica reads
/// and fills (bounded in bytes and time in Redis). /v1/compare looks its reference up under the
/// key the same /v1/render or /v1/fill request has, so a class's compares render it once.
/// A hit is the exact bytes of the first run (the JSON envelope's `stats.time_ms` is that run's).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>

#include "server/execution.h"

namespace shadelab::server {

class RedisClient;

/// A WorkResult as bytes (the Redis tier and Redis job results): one JSON header line, then
/// the body as it is.
std::string serialize_result(const WorkResult& result);
/// The inverse; nullptr for bytes that are not a serialized result.
std::shared_ptr<const WorkResult> parse_result(std::string_view bytes);

enum class CacheTier { kNone, kLocal, kFleet };

class ResultCache {
public:
    struct Options {
        std::uint64_t local_bytes = 64ull << 20;   ///< 0 disables the cache
        std::uint64_t fleet_bytes = 256ull << 20;  ///< Redis tier, all replicas together
        std::uint64_t max_entry_bytes = 8ull << 20;  ///< larger results are not cached
        std::chrono::milliseconds fleet_ttl{3'600'000};
        std::string prefix = "shadelab:";
    };

    /// `redis` may be null (no fleet tier); it must outlive the cache.
    ResultCache(Options options, RedisClient* redis);

    [[nodiscard]] bool enabled() const noexcept { return options_.local_bytes > 0; }
    [[nodiscard]] bool fleet() const noexcept { return redis_ != nullptr && enabled(); }

    /// The in-process tier only (cheap: the I/O thread may call it). Counts a local hit; a miss
    /// is counted by the caller's final outcome (record_miss), after the fleet tier.
    std::shared_ptr<const WorkResult> get_local(const std::string& key);
    /// The Redis tier (a network round trip: workers only). A hit is kept locally too.
    std::shared_ptr<const WorkResult> get_fleet(const std::string& key);
    /// Both tiers (workers only): local, then fleet.
    std::shared_ptr<const WorkResult> get(const std::string& key, CacheTier& tier);
    /// Stores a fresh result in both tiers.
    void put(const std::string& key, const std::shared_ptr<const WorkResult>& result);
    void record_miss() noexcept { misses_.fetch_add(1, std::memory_order_relaxed); }

    /// Prometheus text: hits by tier, misses, bytes and entries of the local tier.
    [[nodiscard]] std::string metrics_text();

private:
    void put_local(const std::string& key, const std::shared_ptr<const WorkResult>& result);

    const Options options_;
    RedisClient* redis_;
    std::mutex mutex_;
    /// Most recently used at the front.
    std::list<std::pair<std::string, std::shared_ptr<const WorkResult>>> lru_;
    std::unordered_map<std::string, decltype(lru_)::iterator> index_;
    std::uint64_t bytes_ = 0;
    std::atomic<std::uint64_t> hits_local_{0};
    std::atomic<std::uint64_t> hits_fleet_{0};
    std::atomic<std::uint64_t> misses_{0};
    std::atomic<std::uint64_t> fleet_errors_{0};
};

/// The response header that says how an answer was made: "hit" (from either tier), "miss"
/// (computed and stored), absent when the cache does not apply (JSON kinds but compare, jobs'
/// result reads, cache off). For /v1/compare it is about the reference render.
inline constexpr std::string_view kCacheHeader = "X-Shadelab-Cache";

}  // namespace shadelab::server
