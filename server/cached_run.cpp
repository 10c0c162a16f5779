#include "server/cached_run.h"

#include <list>
#include <mutex>
#include <unordered_map>

#include "api/png_codec.h"

namespace shadelab::server {

namespace {

/// The decoded pixels of recent compare references, by their cache key: a reference served
/// from the cache would otherwise be PNG-decoded for every compare, which costs more than
/// rendering a small scene again. An LRU of 64 MiB; keyed by a hash of the request and the
/// renderer version, so every server of the process may share it.
class PixelMemo {
public:
    std::shared_ptr<const core::Image8> get(const std::string& key) {
        std::lock_guard lock(mutex_);
        auto it = index_.find(key);
        if (it == index_.end()) return nullptr;
        lru_.splice(lru_.begin(), lru_, it->second);
        return it->second->second;
    }
    void put(const std::string& key, std::shared_ptr<const core::Image8> image) {
        const std::uint64_t size = bytes_of(*image);
        if (size > kCapacity) return;
        std::lock_guard lock(mutex_);
        if (index_.contains(key)) return;
        lru_.emplace_front(key, std::move(image));
        index_.emplace(key, lru_.begin());
        bytes_ += size;
        while (bytes_ > kCapacity) {
            bytes_ -= bytes_of(*lru_.back().second);
            index_.erase(lru_.back().first);
            lru_.pop_back();
        }
    }

private:
    static constexpr std::uint64_t kCapacity = 64ull << 20;
    static std::uint64_t bytes_of(const core::Image8& image) {
        return std::uint64_t(image.width) * std::uint64_t(image.height) * 4 + 256;
    }
    std::mutex mutex_;
    std::list<std::pair<std::string, std::shared_ptr<const core::Image8>>> lru_;
    std::unordered_map<std::string, decltype(lru_)::iterator> index_;
    std::uint64_t bytes_ = 0;
};

PixelMemo& pixel_memo() {
    static PixelMemo memo;
    return memo;
}

}  // namespace

CacheKeys cache_keys(api::Kind kind, const nlohmann::json& body, const api::PngOptions& png) {
    CacheKeys keys;
    if (api::is_image_kind(kind)) {
        keys.result = image_etag(kind, body, png);
    } else if (kind == api::Kind::kCompare) {
        keys.result = api::etag_for(kind, body);
        const auto reference_kind = api::parse_kind(body.at("kind").get<std::string>());
        keys.reference = image_etag(*reference_kind, body.at("request"), api::PngOptions{});
    }
    return keys;
}

std::string_view cache_header_value(CacheTier tier) {
    return tier == CacheTier::kNone ? "miss" : "hit";
}

CachedOutcome run_cached(const api::Task& task, WorkItem& item, const api::PngOptions& png,
                         const std::string& etag, const CacheKeys& keys, ResultCache* cache,
                         const api::Limits& limits) {
    CachedOutcome out;
    if (cache == nullptr || !cache->enabled() || !keys.any()) {
        out.outcome = execute(task, item, png, etag);
        return out;
    }
    out.looked_up = true;
    if (auto hit = cache->get(keys.result, out.tier)) {
        out.outcome = hit;
        return out;
    }
    const api::Task* reference = task.reference_task();
    if (keys.reference.empty() || reference == nullptr) {
        cache->record_miss();
        out.outcome = execute(task, item, png, etag);
        if (out.outcome) cache->put(keys.result, *out.outcome);
        return out;
    }
    // compare: the reference from the cache, or rendered and stored as /v1/render would answer.
    std::shared_ptr<const core::Image8> pixels;
    std::shared_ptr<const WorkResult> image = cache->get(keys.reference, out.tier);
    if (!image) {
        cache->record_miss();
        auto rendered = execute_with(
            item, api::PngOptions{}, keys.reference, reference->pixels(),
            [reference, &pixels](core::RunControl& control) {
                auto output = reference->run(control);
                if (output)
                    if (const auto* i = std::get_if<api::ImageOutput>(&*output))
                        pixels = std::make_shared<const core::Image8>(i->image);
                return output;
            });
        if (!rendered) {
            out.outcome = std::unexpected(std::move(rendered.error()));
            return out;
        }
        image = *rendered;
        cache->put(keys.reference, image);
    } else {
        pixels = pixel_memo().get(keys.reference);
    }
    if (!pixels) {
        // From the fleet tier, or memo evicted: the PNG's pixels (lossless: the same as the
        // render's, so the answer is the same bytes).
        const std::span<const std::uint8_t> bytes(
            reinterpret_cast<const std::uint8_t*>(image->body.data()), image->body.size());
        auto decoded = api::decode_png(bytes, limits, "/request");
        if (!decoded) {
            out.outcome = std::unexpected(std::move(decoded.error()));
            return out;
        }
        pixels = std::make_shared<const core::Image8>(std::move(*decoded));
    }
    pixel_memo().put(keys.reference, pixels);
    out.outcome = execute_with(item, png, etag, task.pixels(),
                               [&task, &pixels](core::RunControl& control) {
                                   return task.run_on_reference(*pixels, control);
                               });
    if (out.outcome) cache->put(keys.result, *out.outcome);
    return out;
}

}  // namespace shadelab::server
