#include "server/cached_run.h"

#include "api/png_codec.h"

namespace shadelab::server {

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
    std::shared_ptr<const WorkResult> image = cache->get(keys.reference, out.tier);
    if (!image) {
        cache->record_miss();
        auto rendered = execute(*reference, item, api::PngOptions{}, keys.reference);
        if (!rendered) {
            out.outcome = std::unexpected(std::move(rendered.error()));
            return out;
        }
        image = *rendered;
        cache->put(keys.reference, image);
    }
    const std::span<const std::uint8_t> bytes(
        reinterpret_cast<const std::uint8_t*>(image->body.data()), image->body.size());
    auto decoded = api::decode_png(bytes, limits, "/request");
    if (!decoded) {
        out.outcome = std::unexpected(std::move(decoded.error()));
        return out;
    }
    out.outcome = execute_with(item, png, etag, task.pixels(),
                               [&task, &decoded](core::RunControl& control) {
                                   return task.run_on_reference(*decoded, control);
                               });
    if (out.outcome) cache->put(keys.result, *out.outcome);
    return out;
}

}  // namespace shadelab::server
