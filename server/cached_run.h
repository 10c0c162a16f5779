#pragma once
/// \file
/// Running a task through the result cache: the same bytes as execute(), computed once per
/// distinct request. Image kinds are looked up by their ETag (the canonical request, the
/// renderer version, the PNG level); a compare answer by the ETag of its whole body, and on a
/// miss its reference by the key the same /v1/render or /v1/fill request has, so that a
/// class's compares against one assignment render the reference once. transform and check
/// (microseconds) are not cached.

#include <string>

#include <nlohmann/json.hpp>

#include "api/operation.h"
#include "server/execution.h"
#include "server/result_cache.h"

namespace shadelab::server {

/// The cache keys of one request; empty strings where the cache does not apply.
struct CacheKeys {
    std::string result;     ///< the answer itself
    std::string reference;  ///< compare: its reference image (a render/fill key)

    [[nodiscard]] bool any() const noexcept { return !result.empty(); }
};

/// Keys of a valid (prepared) request of `kind`.
CacheKeys cache_keys(api::Kind kind, const nlohmann::json& body, const api::PngOptions& png);

struct CachedOutcome {
    WorkOutcome outcome;
    CacheTier tier = CacheTier::kNone;  ///< where the answer (compare: the reference) came from
    bool looked_up = false;             ///< the cache applied (the header is sent)
};

/// On a worker: the answer from the cache or computed (and then stored). A failed run is never
/// stored. `cache` may be null or disabled: then this is execute().
CachedOutcome run_cached(const api::Task& task, WorkItem& item, const api::PngOptions& png,
                         const std::string& etag, const CacheKeys& keys, ResultCache* cache,
                         const api::Limits& limits);

/// "hit" or "miss" for the X-Shadelab-Cache header.
std::string_view cache_header_value(CacheTier tier);

}  // namespace shadelab::server
