#include "server/result_cache.h"

#include "server/redis_client.h"

namespace shadelab::server {

namespace {

/// Stores one entry in Redis and keeps the tier within its bytes: entries are evicted oldest
/// stored first (and any past the TTL), at most 64 per call. KEYS: entry, order (zset by store
/// time), sizes (hash), bytes (counter). ARGV: value, ttl ms, now ms, cap bytes, key prefix.
constexpr std::string_view kCachePutScript = R"lua(
local old = redis.call('HGET', KEYS[3], KEYS[1])
if old then redis.call('DECRBY', KEYS[4], old) end
redis.call('SET', KEYS[1], ARGV[1], 'PX', ARGV[2])
redis.call('ZADD', KEYS[2], ARGV[3], KEYS[1])
redis.call('HSET', KEYS[3], KEYS[1], #ARGV[1])
local total = redis.call('INCRBY', KEYS[4], #ARGV[1])
local expired_before = tonumber(ARGV[3]) - tonumber(ARGV[2])
for i = 1, 64 do
  local oldest = redis.call('ZRANGE', KEYS[2], 0, 0, 'WITHSCORES')
  if #oldest == 0 then break end
  if total <= tonumber(ARGV[4]) and tonumber(oldest[2]) >= expired_before then break end
  local size = redis.call('HGET', KEYS[3], oldest[1]) or '0'
  redis.call('ZREM', KEYS[2], oldest[1])
  redis.call('HDEL', KEYS[3], oldest[1])
  redis.call('DEL', oldest[1])
  total = redis.call('DECRBY', KEYS[4], size)
end
return total
)lua";

std::int64_t now_ms() {
    return std::chrono::duration_cast<std::chrono::milliseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
}

}  // namespace

std::string serialize_result(const WorkResult& r) {
    const nlohmann::json header = {{"image", r.is_image}, {"width", r.width},
                                   {"height", r.height},  {"stats", r.stats},
                                   {"etag", r.etag},      {"pixels", r.pixels}};
    std::string out = header.dump();
    out += '\n';
    out += r.body;
    return out;
}

std::shared_ptr<const WorkResult> parse_result(std::string_view bytes) {
    const auto nl = bytes.find('\n');
    if (nl == std::string_view::npos) return nullptr;
    auto header = nlohmann::json::parse(bytes.substr(0, nl), nullptr, false);
    if (!header.is_object()) return nullptr;
    try {
        auto r = std::make_shared<WorkResult>();
        r->is_image = header.at("image").get<bool>();
        r->width = header.at("width").get<int>();
        r->height = header.at("height").get<int>();
        r->stats = header.at("stats");
        r->etag = header.at("etag").get<std::string>();
        r->pixels = header.at("pixels").get<std::int64_t>();
        r->body.assign(bytes.substr(nl + 1));
        return r;
    } catch (const nlohmann::json::exception&) {
        return nullptr;
    }
}

ResultCache::ResultCache(Options options, RedisClient* redis)
    : options_(std::move(options)), redis_(redis) {}

std::shared_ptr<const WorkResult> ResultCache::get_local(const std::string& key) {
    if (!enabled()) return nullptr;
    std::lock_guard lock(mutex_);
    auto it = index_.find(key);
    if (it == index_.end()) return nullptr;
    lru_.splice(lru_.begin(), lru_, it->second);
    hits_local_.fetch_add(1, std::memory_order_relaxed);
    return it->second->second;
}

std::shared_ptr<const WorkResult> ResultCache::get_fleet(const std::string& key) {
    if (!fleet()) return nullptr;
    const std::string redis_key = options_.prefix + "cache:" + key;
    auto reply = redis_->command({"GET", redis_key});
    if (!reply) {
        fleet_errors_.fetch_add(1, std::memory_order_relaxed);
        return nullptr;
    }
    if (reply->type != RedisReply::Type::kString) return nullptr;
    auto result = parse_result(reply->str);
    if (!result) return nullptr;
    hits_fleet_.fetch_add(1, std::memory_order_relaxed);
    put_local(key, result);
    return result;
}

std::shared_ptr<const WorkResult> ResultCache::get(const std::string& key, CacheTier& tier) {
    tier = CacheTier::kNone;
    if (auto r = get_local(key)) {
        tier = CacheTier::kLocal;
        return r;
    }
    if (auto r = get_fleet(key)) {
        tier = CacheTier::kFleet;
        return r;
    }
    return nullptr;
}

void ResultCache::put_local(const std::string& key,
                            const std::shared_ptr<const WorkResult>& result) {
    const std::uint64_t size = result->bytes() + key.size();
    if (size > options_.local_bytes) return;
    std::lock_guard lock(mutex_);
    if (auto it = index_.find(key); it != index_.end()) {
        lru_.splice(lru_.begin(), lru_, it->second);
        return;  // the same bytes: a deterministic answer
    }
    lru_.emplace_front(key, result);
    index_.emplace(key, lru_.begin());
    bytes_ += size;
    while (bytes_ > options_.local_bytes && !lru_.empty()) {
        auto& last = lru_.back();
        bytes_ -= last.second->bytes() + last.first.size();
        index_.erase(last.first);
        lru_.pop_back();
    }
}

void ResultCache::put(const std::string& key, const std::shared_ptr<const WorkResult>& result) {
    if (!enabled() || !result || result->body.size() > options_.max_entry_bytes) return;
    put_local(key, result);
    if (!fleet()) return;
    const std::string value = serialize_result(*result);
    const std::string entry = options_.prefix + "cache:" + key;
    const std::string order = options_.prefix + "cache-order";
    const std::string sizes = options_.prefix + "cache-sizes";
    const std::string bytes = options_.prefix + "cache-bytes";
    const std::string ttl = std::to_string(options_.fleet_ttl.count());
    const std::string now = std::to_string(now_ms());
    const std::string cap = std::to_string(options_.fleet_bytes);
    auto reply = redis_->command({"EVAL", kCachePutScript, "4", entry, order, sizes, bytes, value,
                                  ttl, now, cap});
    if (!reply || reply->error()) fleet_errors_.fetch_add(1, std::memory_order_relaxed);
}

std::string ResultCache::metrics_text() {
    std::uint64_t bytes = 0, entries = 0;
    {
        std::lock_guard lock(mutex_);
        bytes = bytes_;
        entries = index_.size();
    }
    std::string t;
    t += "# HELP shadelab_cache_requests_total Result-cache lookups, by outcome (hits by tier).\n"
         "# TYPE shadelab_cache_requests_total counter\n";
    t += "shadelab_cache_requests_total{result=\"hit\",tier=\"local\"} " +
         std::to_string(hits_local_.load()) + "\n";
    t += "shadelab_cache_requests_total{result=\"hit\",tier=\"fleet\"} " +
         std::to_string(hits_fleet_.load()) + "\n";
    t += "shadelab_cache_requests_total{result=\"miss\",tier=\"none\"} " +
         std::to_string(misses_.load()) + "\n";
    t += "# HELP shadelab_cache_fleet_errors_total Redis tier calls that failed (the answer was "
         "computed).\n# TYPE shadelab_cache_fleet_errors_total counter\n"
         "shadelab_cache_fleet_errors_total " + std::to_string(fleet_errors_.load()) + "\n";
    t += "# HELP shadelab_cache_bytes Bytes held by the in-process cache.\n"
         "# TYPE shadelab_cache_bytes gauge\nshadelab_cache_bytes " + std::to_string(bytes) + "\n";
    t += "# HELP shadelab_cache_entries Entries of the in-process cache.\n"
         "# TYPE shadelab_cache_entries gauge\nshadelab_cache_entries " +
         std::to_string(entries) + "\n";
    return t;
}

}  // namespace shadelab::server
