#pragma once
/// \file
/// One request and the promise to answer it: what every route handler receives. It holds the
/// request, the reply callback (called exactly once, possibly from a worker) and the matched
/// route, and it runs the checks routes share: the JSON body and its Content-Type, the query
/// parameters of the POST routes, `Accept` for images. Each check answers the problem itself
/// and returns false or nullopt, so a handler just returns.

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "api/png_codec.h"
#include "server/app_state.h"
#include "server/beast.h"
#include "server/execution.h"
#include "server/http_text.h"
#include "server/router.h"

namespace shadelab::server {

/// Retry-After of a 503 for a full queue.
inline constexpr std::string_view kRetryAfterBusy = "1";
/// Retry-After of a 503 while the server drains.
inline constexpr std::string_view kRetryAfterDraining = "5";
/// While a job is unfinished its status says when to look again.
inline constexpr std::string_view kRetryAfterJob = "1";
/// GET /v1/render.png and /v1/fill.png: the answer depends only on the URL and the renderer
/// version, which is part of the ETag (RFC 8246 immutable: never revalidated while fresh).
inline constexpr std::string_view kImmutableCache = "public, max-age=31536000, immutable";

class Exchange {
public:
    Exchange(AppState& app, Request&& req, Reply reply, std::string route, std::string id)
        : app_(app), req_(std::move(req)), reply_(std::move(reply)), route_(std::move(route)),
          id_(std::move(id)) {}

    AppState& app() { return app_; }
    const Request& request() const { return req_; }
    /// The route pattern that matched ("/v1/jobs/{id}"), the metrics label.
    const std::string& route() const { return route_; }
    /// The `{id}` segment of the path, empty for routes without one.
    const std::string& id() const { return id_; }
    /// The reply callback, for work that answers later from a worker (copyable).
    const Reply& reply() const { return reply_; }

    /// Answers now. `job_id` names the job for the access log.
    void answer(Response res, std::string job_id = "") {
        if (!app_.replica.empty()) res.set(kReplicaHeader, app_.replica);
        reply_(Answer{std::move(res), route_, std::move(job_id)});
    }

    /// Content-Type and body: the checks of every POST with a JSON body. nullopt after answering.
    std::optional<nlohmann::json> read_body();
    /// `?png_compression=0..9` (image routes; POST /v1/jobs for image kinds), and `scene` when
    /// `scene` is given (the GET image routes). Other parameters are refused, as unknown body
    /// fields are. False after answering.
    bool read_query(std::string_view query, bool image, api::PngOptions& png,
                    std::optional<std::string>* scene = nullptr);
    /// The image representation `Accept` asks for; nullopt after answering 406.
    std::optional<ImageFormat> image_format();

private:
    AppState& app_;
    Request req_;
    Reply reply_;
    std::string route_;
    std::string id_;
};

/// Admits `task` against the memory budget: its estimated bytes (api::Task::memory_bytes) and
/// the request body's. Returns the task, holding its reservation until the last copy of it is
/// gone (the work item has run or was dropped); or null after answering 503 + Retry-After (the
/// budget is taken now) or 413 (the work needs more than the whole budget).
std::shared_ptr<const api::Task> admit(Exchange& ex, std::unique_ptr<api::Task> task);

/// `res` with `Retry-After: seconds`.
Response with_retry_after(Response res, std::string_view seconds);
/// 503 for a full queue or a drain, with its Retry-After.
Response overload_response(bool draining);
/// The answer for a finished run: PNG or the JSON envelope for images, JSON text otherwise.
Response result_response(const WorkResult& result, ImageFormat format);
/// The entity tag `result_response` sends for `format`.
std::string representation_etag(const WorkResult& result, ImageFormat format);

}  // namespace shadelab::server
