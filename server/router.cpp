#include "server/router.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <memory>

#include "api/json_parse.h"
#include "api/json_reader.h"
#include "api/png_codec.h"
#include "api/scene_url.h"
#include "api/transform/problems.h"
#include "server/execution.h"
#include "server/openapi_document.h"
#include "server/responses.h"
#include "server/static_files.h"

namespace shadelab::server {

namespace {

using nlohmann::json;

constexpr std::string_view kRetryAfterBusy = "1";
constexpr std::string_view kRetryAfterDraining = "5";
/// While a job is unfinished its status says when to look again.
constexpr std::string_view kRetryAfterJob = "1";
/// GET /v1/render.png and /v1/fill.png: the answer depends only on the URL and the renderer
/// version, which is part of the ETag (RFC 8246 immutable: never revalidated while fresh).
constexpr std::string_view kImmutable = "public, max-age=31536000, immutable";

// ---- Small text helpers -------------------------------------------------------------------

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

std::string_view trim(std::string_view s) {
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

// ---- Route table ----------------------------------------------------------------------------

enum class RouteId {
    kIndex, kStatic, kHealthz, kReadyz, kMetrics, kOpenapi, kVersion,
    kRender, kFill, kRenderPng, kFillPng, kTransform, kCheck, kCompare, kProblems,
    kJobsSubmit, kJobStatus, kJobDelete, kJobResult, kJobCancel,
};

struct RouteEntry {
    http::verb method;
    std::string_view pattern;
    RouteId id;
};

const std::vector<RouteEntry>& table() {
    static const std::vector<RouteEntry> kTable = {
        {http::verb::get, "/", RouteId::kIndex},
        {http::verb::get, "/static/{path}", RouteId::kStatic},
        {http::verb::get, "/healthz", RouteId::kHealthz},
        {http::verb::get, "/readyz", RouteId::kReadyz},
        {http::verb::get, "/metrics", RouteId::kMetrics},
        {http::verb::get, "/openapi.json", RouteId::kOpenapi},
        {http::verb::get, "/version", RouteId::kVersion},
        {http::verb::post, "/v1/render", RouteId::kRender},
        {http::verb::post, "/v1/fill", RouteId::kFill},
        {http::verb::get, "/v1/render.png", RouteId::kRenderPng},
        {http::verb::get, "/v1/fill.png", RouteId::kFillPng},
        {http::verb::post, "/v1/transform", RouteId::kTransform},
        {http::verb::post, "/v1/check", RouteId::kCheck},
        {http::verb::post, "/v1/compare", RouteId::kCompare},
        {http::verb::get, "/v1/problems/rotation", RouteId::kProblems},
        {http::verb::post, "/v1/jobs", RouteId::kJobsSubmit},
        {http::verb::get, "/v1/jobs/{id}", RouteId::kJobStatus},
        {http::verb::delete_, "/v1/jobs/{id}", RouteId::kJobDelete},
        {http::verb::get, "/v1/jobs/{id}/result", RouteId::kJobResult},
        {http::verb::post, "/v1/jobs/{id}/cancel", RouteId::kJobCancel},
    };
    return kTable;
}

/// The route patterns split into segments once (matching runs on every request).
const std::vector<std::vector<std::string_view>>& table_segments() {
    static const std::vector<std::vector<std::string_view>> kSegments = [] {
        std::vector<std::vector<std::string_view>> out;
        for (const auto& e : table()) out.push_back(split(e.pattern, '/'));
        return out;
    }();
    return kSegments;
}

/// Matches the segments of a path against a pattern's; `{id}` matches one non-empty segment, a
/// final `{path}` one or more non-empty segments (their text, joined by '/', goes to `id`).
bool match(const std::vector<std::string_view>& pattern,
           const std::vector<std::string_view>& path, std::string& id) {
    if (!pattern.empty() && pattern.back() == "{path}") {
        const std::size_t fixed = pattern.size() - 1;
        if (path.size() <= fixed) return false;
        for (std::size_t i = 0; i < fixed; ++i)
            if (pattern[i] != path[i]) return false;
        id.clear();
        for (std::size_t i = fixed; i < path.size(); ++i) {
            if (path[i].empty()) return false;
            if (i > fixed) id += '/';
            id += path[i];
        }
        return true;
    }
    if (pattern.size() != path.size()) return false;
    for (std::size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] == "{id}") {
            if (path[i].empty()) return false;
            id = std::string(path[i]);
        } else if (pattern[i] != path[i]) {
            return false;
        }
    }
    return true;
}

// ---- Responses --------------------------------------------------------------------------------

Response with_retry_after(Response res, std::string_view seconds) {
    res.set(http::field::retry_after, seconds);
    return res;
}

Response overload_response(bool draining) {
    return with_retry_after(problem_response(overload_problem(draining)),
                            draining ? kRetryAfterDraining : kRetryAfterBusy);
}

api::Problem query_problem(std::string name, std::string message) {
    return api::invalid_field("/" + api::pointer_token(name), std::move(message));
}

/// The answer for a finished run: PNG or the JSON envelope for images, JSON text otherwise.
Response result_response(const WorkResult& result, ImageFormat format) {
    Response res{http::status::ok, 11};
    if (!result.is_image) {
        res.set(http::field::content_type, "application/json");
        res.body() = result.body;
        return res;
    }
    res.set(http::field::vary, "Accept");
    res.set(http::field::cache_control, "no-cache");
    if (format == ImageFormat::kJson) {
        const std::span<const std::uint8_t> bytes(
            reinterpret_cast<const std::uint8_t*>(result.body.data()), result.body.size());
        const json envelope = {{"png_base64", api::base64_encode(bytes)},
                               {"width", result.width},
                               {"height", result.height},
                               {"stats", result.stats}};
        res.set(http::field::content_type, "application/json");
        // Another representation, so another strong tag (RFC 9110 8.8.3).
        std::string tag = result.etag;
        tag.insert(tag.size() - 1, "-json");
        res.set(http::field::etag, tag);
        res.body() = envelope.dump();
    } else {
        res.set(http::field::content_type, "image/png");
        res.set(http::field::etag, result.etag);
        res.body() = result.body;
    }
    return res;
}

std::string representation_etag(const WorkResult& result, ImageFormat format) {
    std::string tag = result.etag;
    if (format == ImageFormat::kJson) tag.insert(tag.size() - 1, "-json");
    return tag;
}

// ---- The handlers -----------------------------------------------------------------------------

class Handler {
public:
    Handler(AppState& app, Request&& req, Reply reply, std::string route, std::string id)
        : app_(app), req_(std::move(req)), reply_(std::move(reply)), route_(std::move(route)),
          id_(std::move(id)) {}

    void answer(Response res, std::string job_id = "") {
        reply_(Answer{std::move(res), route_, std::move(job_id)});
    }

    void dispatch(RouteId id, std::string_view query) {
        switch (id) {
            case RouteId::kIndex: return static_file("/");
            case RouteId::kStatic: return static_file("/static/" + id_);
            case RouteId::kHealthz: return answer(json_response(http::status::ok, {{"status", "ok"}}));
            case RouteId::kReadyz: return readyz();
            case RouteId::kMetrics: return metrics();
            case RouteId::kOpenapi: {
                Response res{http::status::ok, 11};
                res.set(http::field::content_type, "application/json");
                res.body() = std::string(openapi_document());
                return answer(std::move(res));
            }
            case RouteId::kVersion:
                return answer(json_response(
                    http::status::ok, {{"service", "shadelab"},
                                       {"version", std::string(api::renderer_version())},
                                       {"renderer_version", std::string(api::renderer_version())},
                                       {"api_version", "v1"}}));
            case RouteId::kRender: return run_sync(api::Kind::kRender, query);
            case RouteId::kFill: return run_sync(api::Kind::kFill, query);
            case RouteId::kRenderPng: return image_get(api::Kind::kRender, query);
            case RouteId::kFillPng: return image_get(api::Kind::kFill, query);
            case RouteId::kTransform: return run_sync(api::Kind::kTransform, query);
            case RouteId::kCheck: return run_sync(api::Kind::kCheck, query);
            case RouteId::kCompare: return run_sync(api::Kind::kCompare, query);
            case RouteId::kProblems: return problems(query);
            case RouteId::kJobsSubmit: return submit_job(query);
            case RouteId::kJobStatus: return job_status();
            case RouteId::kJobDelete: return job_delete();
            case RouteId::kJobResult: return job_result();
            case RouteId::kJobCancel: return job_cancel();
        }
        answer(problem_response(404, "no such route"));
    }

private:
    void readyz() {
        if (app_.draining)
            return answer(with_retry_after(
                problem_response(503, "the server is draining: it finishes its work and exits"),
                kRetryAfterDraining));
        if (app_.queue.full())
            return answer(with_retry_after(
                problem_response(503, "the work queue is full"), kRetryAfterBusy));
        answer(json_response(http::status::ok, {{"status", "ready"}}));
    }

    void metrics() {
        std::string text = app_.metrics.render();
        auto gauge = [&text](const char* name, const char* help, double value) {
            text += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " gauge\n" +
                    name + " " + std::to_string(value) + "\n";
        };
        gauge("shadelab_queue_depth", "Work items waiting for a worker.",
              static_cast<double>(app_.queue.depth()));
        gauge("shadelab_queue_capacity", "Work items the queue holds at most.",
              static_cast<double>(app_.queue.capacity()));
        gauge("shadelab_workers_busy", "Workers running an item.",
              static_cast<double>(app_.queue.running()));
        gauge("shadelab_workers", "Worker threads.", static_cast<double>(app_.config.workers));
        gauge("shadelab_in_flight_requests", "Requests read and not yet answered.",
              static_cast<double>(app_.in_flight.load()));
        gauge("shadelab_open_connections", "Open client connections.",
              static_cast<double>(app_.connections_open.load()));
        gauge("shadelab_draining", "1 while shutting down.", app_.draining ? 1.0 : 0.0);
        gauge("shadelab_job_result_bytes", "Bytes of finished jobs kept.",
              static_cast<double>(app_.jobs.result_bytes()));
        const auto counts = app_.jobs.count_by_state();
        text += "# HELP shadelab_jobs Jobs held, by state.\n# TYPE shadelab_jobs gauge\n";
        for (std::size_t i = 0; i < counts.size(); ++i)
            text += "shadelab_jobs{state=\"" +
                    std::string(job_state_name(static_cast<JobState>(i))) + "\"} " +
                    std::to_string(counts[i]) + "\n";
        Response res{http::status::ok, 11};
        res.set(http::field::content_type, "text/plain; version=0.0.4; charset=utf-8");
        res.body() = std::move(text);
        answer(std::move(res));
    }

    /// Content-Type and body: the checks of every POST with a JSON body. nullopt after answering.
    std::optional<json> read_body() {
        const auto ct = req_.find(http::field::content_type);
        if (ct == req_.end() || !is_json_content_type(ct->value())) {
            answer(problem_response(
                415, ct == req_.end() ? "a request body needs Content-Type: application/json"
                                      : "the body must be application/json"));
            return std::nullopt;
        }
        auto body = api::parse_json_strict(req_.body());
        if (!body) {
            answer(problem_response(body.error()));
            return std::nullopt;
        }
        return std::move(*body);
    }

    /// `?png_compression=0..9` (image routes; POST /v1/jobs for image kinds), and `scene` when
    /// `scene` is given (the GET image routes). Other parameters are refused, as unknown body
    /// fields are.
    bool read_query(std::string_view query, bool image, api::PngOptions& png,
                    std::optional<std::string>* scene = nullptr) {
        std::map<std::string, std::string> params;
        std::string bad;
        if (!parse_query(query, params, bad)) {
            answer(problem_response(api::bad_request(bad)));
            return false;
        }
        for (const auto& [name, value] : params) {
            if (name == "png_compression" && image) {
                int level = -1;
                const auto [end, ec] =
                    std::from_chars(value.data(), value.data() + value.size(), level);
                if (ec != std::errc{} || end != value.data() + value.size() || level < 0 ||
                    level > 9) {
                    answer(problem_response(
                        query_problem(name, "png_compression must be an integer 0..9")));
                    return false;
                }
                png.compression_level = level;
            } else if (name == "scene" && scene != nullptr) {
                *scene = value;
            } else {
                answer(problem_response(query_problem(name, "unknown query parameter")));
                return false;
            }
        }
        return true;
    }

    std::optional<ImageFormat> image_format() {
        const auto accept = req_.find(http::field::accept);
        const ImageFormat f =
            negotiate_image(accept == req_.end() ? std::string_view{} : accept->value());
        if (f == ImageFormat::kNone) {
            answer(problem_response(406, "images are served as image/png or application/json"));
            return std::nullopt;
        }
        return f;
    }

    void run_sync(api::Kind kind, std::string_view query) {
        const bool image = api::is_image_kind(kind);
        ImageFormat format = ImageFormat::kPng;
        if (image) {
            auto f = image_format();
            if (!f) return;
            format = *f;
        }
        api::PngOptions png;
        if (!read_query(query, image, png)) return;
        auto body = read_body();
        if (!body) return;
        submit_sync(kind, *body, png, format, false);
    }

    /// The static files: 200 with a strong ETag, or 304 for a matching If-None-Match.
    void static_file(const std::string& url) {
        const StaticFile* file = find_static_file(url);
        if (file == nullptr) return answer(problem_response(404, "no such file; see /"));
        Response res{http::status::ok, 11};
        res.set(http::field::etag, file->etag);
        res.set(http::field::cache_control, file->cache_control);
        if (auto inm = req_.find(http::field::if_none_match);
            inm != req_.end() && if_none_match(inm->value(), file->etag)) {
            res.result(http::status::not_modified);
            return answer(std::move(res));
        }
        res.set(http::field::content_type, file->content_type);
        res.set("X-Content-Type-Options", "nosniff");
        res.body() = std::string(file->bytes);
        answer(std::move(res));
    }

    /// GET /v1/render.png?scene=S and /v1/fill.png?scene=S: the POST of the body S encodes
    /// (api/scene_url.h), with an immutable cache lifetime; 414 past --url-limit.
    void image_get(api::Kind kind, std::string_view query) {
        const std::string_view target = req_.target();
        if (target.size() > app_.config.url_limit)
            return answer(problem_response(
                414, "the URL has " + std::to_string(target.size()) + " bytes, over the limit of " +
                         std::to_string(app_.config.url_limit) + "; POST the JSON body to /v1/" +
                         std::string(api::kind_name(kind)) + " instead"));
        auto format = image_format();
        if (!format) return;
        api::PngOptions png;
        std::optional<std::string> scene;
        if (!read_query(query, true, png, &scene)) return;
        if (!scene)
            return answer(problem_response(api::invalid_field(
                std::string(api::kScenePointer),
                "scene is required: the JSON body, deflated (zlib) and base64url-encoded")));
        auto text = api::decode_scene(*scene, app_.config.body_limit);
        if (!text) return answer(problem_response(text.error()));
        auto body = api::parse_json_strict(*text);
        if (!body) return answer(problem_response(body.error()));
        if (kind == api::Kind::kFill && body->is_object()) {
            if (auto v = body->find("visualize"); v != body->end() && *v == "steps")
                return answer(problem_response(api::invalid_field(
                    "/visualize", "\"steps\" answers JSON: POST it to /v1/fill")));
        }
        submit_sync(kind, *body, png, *format, true);
    }

    /// Prepares `body` and runs it through the queue; `immutable` for the GET image routes (a
    /// matching If-None-Match is a 304 at once, success carries kImmutable).
    void submit_sync(api::Kind kind, const json& body, const api::PngOptions& png,
                     ImageFormat format, bool immutable) {
        const bool image = api::is_image_kind(kind);
        auto task = app_.config.prepare(kind, body, app_.config.limits);
        if (!task) return answer(problem_response(task.error()));
        if (app_.draining) return answer(overload_response(true));

        const std::string etag = image ? image_etag(kind, body, png) : std::string();
        if (immutable) {
            WorkResult probe;
            probe.etag = etag;
            const std::string tag = representation_etag(probe, format);
            if (auto inm = req_.find(http::field::if_none_match);
                inm != req_.end() && if_none_match(inm->value(), tag)) {
                Response res{http::status::not_modified, 11};
                res.set(http::field::etag, tag);
                res.set(http::field::vary, "Accept");
                res.set(http::field::cache_control, kImmutable);
                return answer(std::move(res));
            }
        }
        std::shared_ptr<const api::Task> shared_task(std::move(*task));
        // The reply is moved into the work item; the item answers from the worker.
        auto item = std::make_shared<WorkItem>(
            WorkItem::Clock::now() + app_.config.job_deadline,
            [&app = app_, kind, shared_task, png, etag, format, immutable, reply = reply_,
             route = route_](WorkItem& self) {
                auto outcome = execute(*shared_task, self, png, etag);
                Answer a;
                a.route = route;
                if (outcome) {
                    app.metrics.observe_work(std::string(api::kind_name(kind)),
                                             (*outcome)->pixels);
                    a.response = result_response(**outcome, format);
                    if (immutable && (*outcome)->is_image)
                        a.response.set(http::field::cache_control, kImmutable);
                } else {
                    a.response = problem_response(outcome.error());
                    if (outcome.error().status == 503)
                        a.response.set(http::field::retry_after, kRetryAfterBusy);
                }
                reply(std::move(a));
            });
        if (!app_.queue.try_submit(item)) return answer(overload_response(false));
    }

    void problems(std::string_view query) {
        std::map<std::string, std::string> params;
        std::string bad;
        if (!parse_query(query, params, bad))
            return answer(problem_response(api::bad_request(bad)));
        auto result = api::rotation_problems(params, app_.config.limits);
        if (!result) return answer(problem_response(result.error()));
        answer(json_response(http::status::ok, *result));
    }

    // ---- Jobs ---------------------------------------------------------------------------------

    Response status_response(http::status status, const JobView& job) {
        Response res = json_response(status, job.to_json());
        if (!job.finished()) res.set(http::field::retry_after, kRetryAfterJob);
        return res;
    }

    void submit_job(std::string_view query) {
        auto body = read_body();
        if (!body) return;
        // The envelope: {"kind", "request"}, unknown fields refused.
        api::Errors errors;
        std::optional<std::string> kind_name;
        const json* request = nullptr;
        {
            api::ObjectReader envelope(*body, "", errors);
            if (envelope.valid()) {
                kind_name = envelope.one_of("kind",
                                            {"render", "fill", "transform", "check", "compare"});
                request = envelope.require("request");
                envelope.finish();
            }
        }
        if (!errors.empty()) return answer(problem_response(errors.problem()));
        const api::Kind kind = *api::parse_kind(*kind_name);
        api::PngOptions png;
        if (!read_query(query, api::is_image_kind(kind), png)) return;

        std::string key;
        if (auto k = req_.find("Idempotency-Key"); k != req_.end()) {
            key = std::string(k->value());
            const bool visible = std::all_of(key.begin(), key.end(), [](char c) {
                return c > 0x20 && c < 0x7f;
            });
            if (key.empty() || key.size() > 255 || !visible)
                return answer(problem_response(
                    api::bad_request("Idempotency-Key must be 1..255 visible ASCII characters")));
        }

        auto task = app_.config.prepare(kind, *request, app_.config.limits);
        if (!task) {
            // Pointers are into the whole body: prefix the inner request's.
            api::Problem p = std::move(task.error());
            for (auto& e : p.errors) e.pointer = "/request" + e.pointer;
            return answer(problem_response(p));
        }
        if (app_.draining) return answer(overload_response(true));

        const std::string etag =
            api::is_image_kind(kind) ? image_etag(kind, *request, png) : std::string();
        const std::string fingerprint =
            api::etag_for(kind, *request) + "/z" + std::to_string(png.compression_level);
        auto submitted = app_.jobs.submit(kind, std::shared_ptr<const api::Task>(std::move(*task)),
                                          etag, png, key, fingerprint, app_.queue,
                                          app_.config.job_deadline);
        using S = JobStore::SubmitStatus;
        switch (submitted.status) {
            case S::kOverloaded: return answer(overload_response(false));
            case S::kKeyConflict:
                return answer(problem_response(api::invalid_field(
                    "", "this Idempotency-Key was used with another request body")));
            case S::kCreated:
            case S::kReplayed: {
                Response res = status_response(http::status::accepted, *submitted.job);
                res.set(http::field::location, "/v1/jobs/" + submitted.job->id);
                if (submitted.status == S::kReplayed) res.set("Idempotent-Replayed", "true");
                return answer(std::move(res), submitted.job->id);
            }
        }
    }

    Response not_found_job() {
        return problem_response(404, "no job with this id (it may have expired or been deleted)");
    }

    void job_status() {
        auto job = app_.jobs.get(id_);
        if (!job) return answer(not_found_job(), id_);
        answer(status_response(http::status::ok, *job), id_);
    }

    void job_result() {
        auto job = app_.jobs.get(id_);
        if (!job) return answer(not_found_job(), id_);
        if (job->state != JobState::kSucceeded) {
            const std::string detail =
                job->finished() ? "the job " + std::string(job_state_name(job->state)) +
                                      "; GET /v1/jobs/" + id_ + " says why"
                                : "the job is " + std::string(job_state_name(job->state)) +
                                      "; its result is not ready";
            Response res = problem_response(409, detail);
            if (!job->finished()) res.set(http::field::retry_after, kRetryAfterJob);
            return answer(std::move(res), id_);
        }
        ImageFormat format = ImageFormat::kPng;
        if (job->result->is_image) {
            auto f = image_format();
            if (!f) return;
            format = *f;
            if (auto inm = req_.find(http::field::if_none_match); inm != req_.end()) {
                const std::string tag = representation_etag(*job->result, format);
                if (if_none_match(inm->value(), tag)) {
                    Response res{http::status::not_modified, 11};
                    res.set(http::field::etag, tag);
                    res.set(http::field::vary, "Accept");
                    res.set(http::field::cache_control, "no-cache");
                    return answer(std::move(res), id_);
                }
            }
        }
        answer(result_response(*job->result, format), id_);
    }

    void job_cancel() {
        std::optional<JobView> view;
        switch (app_.jobs.cancel(id_, app_.queue, view)) {
            case JobStore::ChangeStatus::kNotFound: return answer(not_found_job(), id_);
            case JobStore::ChangeStatus::kConflict:
                return answer(problem_response(409, "the job already " +
                                                        std::string(job_state_name(view->state)) +
                                                        "; only a queued or running job cancels"),
                              id_);
            case JobStore::ChangeStatus::kDone:
                return answer(status_response(http::status::ok, *view), id_);
        }
    }

    void job_delete() {
        switch (app_.jobs.forget(id_)) {
            case JobStore::ChangeStatus::kNotFound: return answer(not_found_job(), id_);
            case JobStore::ChangeStatus::kConflict:
                return answer(problem_response(
                                  409, "the job is not finished; cancel it first, then delete it"),
                              id_);
            case JobStore::ChangeStatus::kDone:
                return answer(Response{http::status::no_content, 11}, id_);
        }
    }

    AppState& app_;
    Request req_;
    Reply reply_;
    std::string route_;
    std::string id_;
};

}  // namespace

const std::vector<RouteInfo>& Router::routes() {
    static const std::vector<RouteInfo> kRoutes = [] {
        std::vector<RouteInfo> out;
        for (const auto& e : table()) out.push_back({e.method, e.pattern});
        return out;
    }();
    return kRoutes;
}

void Router::handle(Request&& req, Reply reply) {
    const std::string_view target = req.target();
    // Origin-form only ("/path?query"); absolute-form and "*" are not for an origin server.
    if (target.empty() || target.front() != '/') {
        reply(Answer{problem_response(400, "the request target must be a path starting with /"),
                     "unmatched", ""});
        return;
    }
    const std::size_t q = target.find('?');
    const std::string path(target.substr(0, q));
    const std::string query(q == std::string_view::npos ? std::string_view{} : target.substr(q + 1));

    const auto segments = split(path, '/');
    const auto& patterns = table_segments();
    std::string allow;
    for (std::size_t r = 0; r < table().size(); ++r) {
        const RouteEntry& e = table()[r];
        std::string id;
        if (!match(patterns[r], segments, id)) continue;
        if (e.method != req.method()) {
            if (!allow.empty()) allow += ", ";
            allow += std::string(http::to_string(e.method));
            continue;
        }
        Handler handler(app_, std::move(req), std::move(reply), std::string(e.pattern), id);
        handler.dispatch(e.id, query);
        return;
    }
    if (!allow.empty()) {
        // The pattern of the path, for the metrics label.
        std::string route = "unmatched";
        for (std::size_t r = 0; r < table().size(); ++r) {
            std::string id;
            if (match(patterns[r], segments, id)) route = std::string(table()[r].pattern);
        }
        Response res = problem_response(405, "this path does not take " +
                                                 std::string(req.method_string()));
        res.set(http::field::allow, allow);
        reply(Answer{std::move(res), route, ""});
        return;
    }
    reply(Answer{problem_response(404, "no such route; see /openapi.json"), "unmatched", ""});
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
    accept = trim(accept);
    if (accept.empty()) return ImageFormat::kPng;
    // The q of the most specific range matching each type (RFC 9110 12.5.1).
    double q_png = -1, q_json = -1;
    int spec_png = -1, spec_json = -1;
    for (std::string_view range : split(accept, ',')) {
        const auto params = split(range, ';');
        const std::string type = lower(trim(params[0]));
        double q = 1.0;
        for (std::size_t i = 1; i < params.size(); ++i) {
            const std::string p = lower(trim(params[i]));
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
    if (lower(trim(params[0])) != "application/json") return false;
    for (std::size_t i = 1; i < params.size(); ++i) {
        const std::string p = lower(trim(params[i]));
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
        t = trim(t);
        if (t.rfind("W/", 0) == 0) t.remove_prefix(2);
        return t;
    };
    for (std::string_view candidate : split(header, ',')) {
        const auto c = trim(candidate);
        if (c == "*" || opaque(c) == opaque(etag)) return true;
    }
    return false;
}

}  // namespace shadelab::server
