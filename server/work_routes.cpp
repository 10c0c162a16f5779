#include "server/work_routes.h"

#include <memory>

#include "api/transform/check_text.h"
#include "server/cached_run.h"
#include "server/exchange.h"
#include "server/responses.h"

namespace shadelab::server {

namespace {

/// On the worker: runs the task through the cache and makes the answer. The task (and its
/// admitted memory) is released before the answer is sent.
Answer answer_work(AppState& app, api::Kind kind, std::shared_ptr<const api::Task>& task,
                   WorkItem& item, const api::PngOptions& png, const std::string& etag,
                   const CacheKeys& keys, ImageFormat format, bool immutable,
                   const std::string& route) {
    auto run = run_cached(*task, item, png, etag, keys, &app.cache, app.config.limits);
    task.reset();
    auto& outcome = run.outcome;
    Answer a;
    a.route = route;
    if (outcome) {
        if (run.tier == CacheTier::kNone)
            app.metrics.observe_work(std::string(api::kind_name(kind)), (*outcome)->pixels);
        a.response = result_response(**outcome, format);
        if (run.looked_up) a.response.set(kCacheHeader, cache_header_value(run.tier));
        if (immutable && (*outcome)->is_image)
            a.response.set(http::field::cache_control, kImmutableCache);
    } else {
        a.response = problem_response(outcome.error());
        if (outcome.error().status == 503)
            a.response.set(http::field::retry_after, kRetryAfterBusy);
    }
    if (!app.replica.empty()) a.response.set(kReplicaHeader, app.replica);
    return a;
}

void run_sync(Exchange& ex, api::Kind kind, std::string_view query) {
    const bool image = api::is_image_kind(kind);
    ImageFormat format = ImageFormat::kPng;
    if (image) {
        auto f = ex.image_format();
        if (!f) return;
        format = *f;
    }
    api::PngOptions png;
    if (!ex.read_query(query, image, png)) return;
    auto body = ex.read_body();
    if (!body) return;
    // A check or compare without `lang` speaks the language of Accept-Language, if it names one.
    if (const auto al = ex.request().find(http::field::accept_language);
        (kind == api::Kind::kCheck || kind == api::Kind::kCompare) &&
        al != ex.request().end() && body->is_object() &&
        (!body->contains("lang") || (*body)["lang"].is_null()))
        if (const auto lang = api::language_from_accept(al->value()))
            (*body)["lang"] = *lang == api::Lang::kRu ? "ru" : "en";
    submit_work(ex, kind, std::move(*body), png, format, false);
}

}  // namespace

void submit_work(Exchange& ex, api::Kind kind, nlohmann::json body, const api::PngOptions& png,
                 ImageFormat format, bool immutable) {
    AppState& app = ex.app();
    const bool image = api::is_image_kind(kind);
    auto task = app.config.prepare(kind, body, app.config.limits);
    if (!task) return ex.answer(problem_response(task.error()));
    if (app.draining) return ex.answer(overload_response(true));

    // The ETag and the cache keys hash the request's canonical text, which grows with the
    // request: for a large body (an uploaded PNG) the worker computes them, and the body moves
    // into the work item instead. The in-process cache is then looked up there too.
    if (!immutable && ex.request().body().size() > kKeysOnIoThreadMaxBody) {
        std::shared_ptr<const api::Task> shared_task = admit(ex, std::move(*task));
        if (!shared_task) return;
        auto item = std::make_shared<WorkItem>(
            WorkItem::Clock::now() + app.config.job_deadline,
            [&app, kind, shared_task, png, format,
             body = std::make_shared<const nlohmann::json>(std::move(body)), reply = ex.reply(),
             route = ex.route()](WorkItem& self) mutable {
                const std::string etag =
                    api::is_image_kind(kind) ? image_etag(kind, *body, png) : std::string();
                CacheKeys keys;
                if (app.cache.enabled()) keys = cache_keys(kind, *body, png);
                body.reset();
                reply(answer_work(app, kind, shared_task, self, png, etag, keys, format, false,
                                  route));
            });
        if (!app.queue.try_submit(item)) return ex.answer(overload_response(false));
        return;
    }

    const std::string etag = image ? image_etag(kind, body, png) : std::string();
    if (immutable && image) {
        WorkResult probe;
        probe.etag = etag;
        const std::string tag = representation_etag(probe, format);
        if (auto inm = ex.request().find(http::field::if_none_match);
            inm != ex.request().end() && if_none_match(inm->value(), tag)) {
            Response res{http::status::not_modified, 11};
            res.set(http::field::etag, tag);
            res.set(http::field::vary, "Accept");
            res.set(http::field::cache_control, kImmutableCache);
            return ex.answer(std::move(res));
        }
    }
    CacheKeys keys;
    if (app.cache.enabled()) keys = cache_keys(kind, body, png);
    // An answer computed before, in this process: no queue, no worker, no memory admitted.
    if (keys.any()) {
        if (auto hit = app.cache.get_local(keys.result)) {
            Response res = result_response(*hit, format);
            res.set(kCacheHeader, cache_header_value(CacheTier::kLocal));
            if (immutable && hit->is_image) res.set(http::field::cache_control, kImmutableCache);
            if (!app.replica.empty()) res.set(kReplicaHeader, app.replica);
            return ex.answer(std::move(res));
        }
    }
    std::shared_ptr<const api::Task> shared_task = admit(ex, std::move(*task));
    if (!shared_task) return;
    // The reply is copied into the work item; the item answers from the worker.
    auto item = std::make_shared<WorkItem>(
        WorkItem::Clock::now() + app.config.job_deadline,
        [&app, kind, shared_task, png, etag, format, immutable, keys = std::move(keys),
         reply = ex.reply(), route = ex.route()](WorkItem& self) mutable {
            reply(answer_work(app, kind, shared_task, self, png, etag, keys, format, immutable,
                              route));
        });
    if (!app.queue.try_submit(item)) return ex.answer(overload_response(false));
}

void run_render(Exchange& ex, std::string_view query) { run_sync(ex, api::Kind::kRender, query); }
void run_fill(Exchange& ex, std::string_view query) { run_sync(ex, api::Kind::kFill, query); }
void run_transform(Exchange& ex, std::string_view query) {
    run_sync(ex, api::Kind::kTransform, query);
}
void run_check(Exchange& ex, std::string_view query) { run_sync(ex, api::Kind::kCheck, query); }
void run_compare(Exchange& ex, std::string_view query) {
    run_sync(ex, api::Kind::kCompare, query);
}

}  // namespace shadelab::server
