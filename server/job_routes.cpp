#include "server/job_routes.h"

#include <algorithm>
#include <memory>
#include <optional>
#include <string>

#include "api/json_reader.h"
#include "server/exchange.h"
#include "server/responses.h"

namespace shadelab::server {

namespace {

Response status_response(http::status status, const JobView& job) {
    Response res = json_response(status, job.to_json());
    if (!job.finished()) res.set(http::field::retry_after, kRetryAfterJob);
    return res;
}

Response unavailable_response(const std::string& why = "Redis cannot be reached") {
    return with_retry_after(problem_response(backend_unavailable_problem(why)), kRetryAfterBusy);
}

Response not_found_job() {
    return problem_response(404, "no job with this id (it may have expired or been deleted)");
}

}  // namespace

void submit_job(Exchange& ex, std::string_view query) {
    AppState& app = ex.app();
    auto body = ex.read_body();
    if (!body) return;
    // The envelope: {"kind", "request"}, unknown fields refused.
    api::Errors errors;
    std::optional<std::string> kind_name;
    const nlohmann::json* request = nullptr;
    {
        api::ObjectReader envelope(*body, "", errors);
        if (envelope.valid()) {
            kind_name = envelope.one_of("kind",
                                        {"render", "fill", "transform", "check", "compare"});
            request = envelope.require("request");
            envelope.finish();
        }
    }
    if (!errors.empty()) return ex.answer(problem_response(errors.problem()));
    const api::Kind kind = *api::parse_kind(*kind_name);
    api::PngOptions png;
    if (!ex.read_query(query, api::is_image_kind(kind), png)) return;

    std::string key;
    if (auto k = ex.request().find("Idempotency-Key"); k != ex.request().end()) {
        key = std::string(k->value());
        const bool visible = std::all_of(key.begin(), key.end(), [](char c) {
            return c > 0x20 && c < 0x7f;
        });
        if (key.empty() || key.size() > 255 || !visible)
            return ex.answer(problem_response(
                api::bad_request("Idempotency-Key must be 1..255 visible ASCII characters")));
    }

    auto task = app.config.prepare(kind, *request, app.config.limits);
    if (!task) {
        // Pointers are into the whole body: prefix the inner request's.
        api::Problem p = std::move(task.error());
        for (auto& e : p.errors) e.pointer = "/request" + e.pointer;
        return ex.answer(problem_response(p));
    }
    if (app.draining) return ex.answer(overload_response(true));

    const std::string etag =
        api::is_image_kind(kind) ? image_etag(kind, *request, png) : std::string();
    // The fingerprint (a hash of the canonical request) matters only with an Idempotency-Key:
    // without one it is not computed (it grows with the request).
    const std::string fingerprint =
        key.empty() ? std::string()
                    : api::etag_for(kind, *request) + "/z" + std::to_string(png.compression_level);
    std::shared_ptr<const api::Task> admitted = admit(ex, std::move(*task));
    if (!admitted) return;
    JobSubmission submission;
    submission.kind = kind;
    submission.request = request;
    submission.task = std::move(admitted);
    submission.etag = etag;
    submission.png = png;
    submission.idempotency_key = key;
    submission.fingerprint = fingerprint;
    auto submitted = app.jobs->submit(std::move(submission));
    using S = JobStore::SubmitStatus;
    switch (submitted.status) {
        case S::kOverloaded: return ex.answer(overload_response(false));
        case S::kUnavailable: return ex.answer(unavailable_response());
        case S::kKeyConflict:
            return ex.answer(problem_response(api::invalid_field(
                "", "this Idempotency-Key was used with another request body")));
        case S::kCreated:
        case S::kReplayed: {
            Response res = status_response(http::status::accepted, *submitted.job);
            res.set(http::field::location, "/v1/jobs/" + submitted.job->id);
            if (submitted.status == S::kReplayed) res.set("Idempotent-Replayed", "true");
            return ex.answer(std::move(res), submitted.job->id);
        }
    }
}

void job_status(Exchange& ex, std::string_view) {
    AppState& app = ex.app();
    const std::string& id = ex.id();
    auto found = app.jobs->get(id, false);
    if (!found)
        return ex.answer(with_retry_after(problem_response(found.error()), kRetryAfterBusy), id);
    auto& job = *found;
    if (!job) return ex.answer(not_found_job(), id);
    // A failed job's status carries its error: that is its outcome, delivered.
    if (job->state == JobState::kFailed && ex.request().method() != http::verb::head)
        app.jobs->mark_fetched(id);
    ex.answer(status_response(http::status::ok, *job), id);
}

void job_result(Exchange& ex, std::string_view) {
    AppState& app = ex.app();
    const std::string& id = ex.id();
    auto found = app.jobs->get(id, true);
    if (!found)
        return ex.answer(with_retry_after(problem_response(found.error()), kRetryAfterBusy), id);
    auto& job = *found;
    if (!job) return ex.answer(not_found_job(), id);
    // The outcome is delivered by a GET (not HEAD) that is answered 200, 304 or, for a failed
    // job, 409 (the drain lingers until then: Server::wait_drained).
    const bool delivers = ex.request().method() != http::verb::head;
    if (job->state != JobState::kSucceeded) {
        if (delivers && job->state == JobState::kFailed) app.jobs->mark_fetched(id);
        const std::string detail =
            job->finished() ? "the job " + std::string(job_state_name(job->state)) +
                                  "; GET /v1/jobs/" + id + " says why"
                            : "the job is " + std::string(job_state_name(job->state)) +
                                  "; its result is not ready";
        Response res = problem_response(409, detail);
        if (!job->finished()) res.set(http::field::retry_after, kRetryAfterJob);
        return ex.answer(std::move(res), id);
    }
    ImageFormat format = ImageFormat::kPng;
    if (job->result->is_image) {
        auto f = ex.image_format();
        if (!f) return;
        format = *f;
        if (auto inm = ex.request().find(http::field::if_none_match); inm != ex.request().end()) {
            const std::string tag = representation_etag(*job->result, format);
            if (if_none_match(inm->value(), tag)) {
                if (delivers) app.jobs->mark_fetched(id);
                Response res{http::status::not_modified, 11};
                res.set(http::field::etag, tag);
                res.set(http::field::vary, "Accept");
                res.set(http::field::cache_control, "no-cache");
                return ex.answer(std::move(res), id);
            }
        }
    }
    Response res = result_response(*job->result, format);
    if (delivers) app.jobs->mark_fetched(id);
    if (!job->ran_by.empty()) res.set("X-Shadelab-Ran-By", job->ran_by);
    ex.answer(std::move(res), id);
}

void job_cancel(Exchange& ex, std::string_view) {
    AppState& app = ex.app();
    const std::string& id = ex.id();
    std::optional<JobView> view;
    switch (app.jobs->cancel(id, view)) {
        case JobStore::ChangeStatus::kUnavailable: return ex.answer(unavailable_response(), id);
        case JobStore::ChangeStatus::kNotFound: return ex.answer(not_found_job(), id);
        case JobStore::ChangeStatus::kConflict:
            return ex.answer(problem_response(409, "the job already " +
                                                    std::string(job_state_name(view->state)) +
                                                    "; only a queued or running job cancels"),
                          id);
        case JobStore::ChangeStatus::kDone:
            return ex.answer(status_response(http::status::ok, *view), id);
    }
}

void job_delete(Exchange& ex, std::string_view) {
    AppState& app = ex.app();
    const std::string& id = ex.id();
    switch (app.jobs->forget(id)) {
        case JobStore::ChangeStatus::kUnavailable: return ex.answer(unavailable_response(), id);
        case JobStore::ChangeStatus::kNotFound: return ex.answer(not_found_job(), id);
        case JobStore::ChangeStatus::kConflict:
            return ex.answer(problem_response(
                              409, "the job is not finished; cancel it first, then delete it"),
                          id);
        case JobStore::ChangeStatus::kDone:
            return ex.answer(Response{http::status::no_content, 11}, id);
    }
}

}  // namespace shadelab::server
