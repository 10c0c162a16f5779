#include "server/job_store.h"

#include <cstdio>
#include <ctime>

namespace shadelab::server {

namespace {

/// What a finished job costs besides its result bytes (its record, its error): counted so
/// that a flood of failing jobs is bounded by the memory cap too.
constexpr std::uint64_t kJobOverhead = 1024;

}  // namespace

struct JobStore::Job {
    std::string id;
    api::Kind kind = api::Kind::kRender;
    JobState state = JobState::kQueued;
    std::chrono::system_clock::time_point created_at;
    std::optional<std::chrono::system_clock::time_point> started_at;
    std::optional<std::chrono::system_clock::time_point> finished_at;
    std::optional<api::Problem> error;
    std::shared_ptr<const WorkResult> result;
    std::shared_ptr<WorkItem> work;
    std::string key;
    std::uint64_t bytes = 0;  ///< counted in bytes_ once finished
    std::multimap<Clock::time_point, std::string>::iterator order;
    bool in_order = false;
    bool unfetched = false;  ///< succeeded or failed, and no client fetched its outcome yet
};

std::string_view job_state_name(JobState state) {
    switch (state) {
        case JobState::kQueued: return "queued";
        case JobState::kRunning: return "running";
        case JobState::kSucceeded: return "succeeded";
        case JobState::kFailed: return "failed";
        case JobState::kCanceled: return "canceled";
    }
    return "unknown";
}

std::string rfc3339(std::chrono::system_clock::time_point t) {
    const auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count();
    const std::time_t seconds = static_cast<std::time_t>(ms / 1000);
    std::tm tm{};
    gmtime_r(&seconds, &tm);
    char buf[96];
    std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                  tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                  static_cast<int>(ms % 1000));
    return buf;
}

nlohmann::json JobView::to_json() const {
    auto time_or_null = [](const std::optional<std::chrono::system_clock::time_point>& t) {
        return t ? nlohmann::json(rfc3339(*t)) : nlohmann::json(nullptr);
    };
    // the v1 API: progress is 0 while queued and 1 once succeeded.
    double p = progress;
    if (state == JobState::kQueued) p = 0.0;
    if (state == JobState::kSucceeded) p = 1.0;
    if (p < 0.0) p = 0.0;
    if (p > 1.0) p = 1.0;
    return {
        {"id", id},
        {"kind", std::string(api::kind_name(kind))},
        {"status", std::string(job_state_name(state))},
        {"progress", p},
        {"created_at", rfc3339(created_at)},
        {"started_at", time_or_null(started_at)},
        {"finished_at", time_or_null(finished_at)},
        {"error", error ? error->to_json() : nlohmann::json(nullptr)},
        {"result_url", state == JobState::kSucceeded ? nlohmann::json("/v1/jobs/" + id + "/result")
                                                     : nlohmann::json(nullptr)},
    };
}

JobStore::JobStore(std::chrono::milliseconds ttl, std::uint64_t memory_cap, Now now,
                   std::function<void()> on_fetched)
    : ttl_(ttl),
      memory_cap_(memory_cap),
      now_(std::move(now)),
      on_fetched_(std::move(on_fetched)),
      rng_(std::random_device{}()) {}

JobView JobStore::view_of(const Job& job) {
    JobView v;
    v.id = job.id;
    v.kind = job.kind;
    v.state = job.state;
    v.progress = job.work ? job.work->control().progress() : 0.0;
    v.created_at = job.created_at;
    v.started_at = job.started_at;
    v.finished_at = job.finished_at;
    v.error = job.error;
    v.result = job.result;
    return v;
}

std::string JobStore::new_id_locked() {
    for (;;) {
        char buf[33];
        std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(rng_()),
                      static_cast<unsigned long long>(rng_()));
        if (!jobs_.contains(buf)) return buf;
    }
}

JobStore::Submitted JobStore::submit(api::Kind kind, std::shared_ptr<const api::Task> task,
                                     std::string etag, api::PngOptions png,
                                     const std::string& idempotency_key,
                                     const std::string& fingerprint, WorkQueue& queue,
                                     std::chrono::milliseconds deadline) {
    std::lock_guard lock(mutex_);
    sweep_locked(now_());
    if (!idempotency_key.empty()) {
        if (auto it = keys_.find(idempotency_key); it != keys_.end()) {
            if (it->second.first != fingerprint) return {SubmitStatus::kKeyConflict, std::nullopt};
            if (auto job = jobs_.find(it->second.second); job != jobs_.end())
                return {SubmitStatus::kReplayed, view_of(*job->second)};
            keys_.erase(it);
        }
    }
    auto job = std::make_shared<Job>();
    job->id = new_id_locked();
    job->kind = kind;
    job->created_at = std::chrono::system_clock::now();
    job->key = idempotency_key;
    std::weak_ptr<Job> weak = job;
    job->work = std::make_shared<WorkItem>(
        WorkItem::Clock::now() + deadline,
        [this, weak, task = std::move(task), etag = std::move(etag),
         png](WorkItem& item) mutable {
            auto j = weak.lock();
            if (!j) return;
            {
                std::lock_guard guard(mutex_);
                if (j->state != JobState::kQueued) return;  // canceled while queued
                j->state = JobState::kRunning;
                j->started_at = std::chrono::system_clock::now();
            }
            auto outcome = execute(*task, item, png, etag);
            // The task (and the memory it was admitted with) goes before the job is seen done.
            task.reset();
            finish(j, std::move(outcome));
        });
    if (!queue.try_submit(job->work)) return {SubmitStatus::kOverloaded, std::nullopt};
    jobs_.emplace(job->id, job);
    if (!idempotency_key.empty()) keys_[idempotency_key] = {fingerprint, job->id};
    return {SubmitStatus::kCreated, view_of(*job)};
}

void JobStore::finish(const std::shared_ptr<Job>& job, WorkOutcome outcome) {
    std::lock_guard lock(mutex_);
    // Canceled while running: the cancel already finished the job; drop what the run made.
    if (job->state != JobState::kRunning || !jobs_.contains(job->id)) return;
    job->finished_at = std::chrono::system_clock::now();
    if (outcome) {
        job->state = JobState::kSucceeded;
        job->result = std::move(*outcome);
    } else if (outcome.error().status == 409) {
        job->state = JobState::kCanceled;
        job->error = std::move(outcome.error());
    } else {
        job->state = JobState::kFailed;
        job->error = std::move(outcome.error());
    }
    if (job->state != JobState::kCanceled) {
        job->unfetched = true;
        ++unfetched_;
    }
    job->bytes = kJobOverhead + (job->result ? job->result->body.size() : 0);
    bytes_ += job->bytes;
    job->order = finished_order_.emplace(now_(), job->id);
    job->in_order = true;
    sweep_locked(now_());
}

std::optional<JobView> JobStore::get(const std::string& id) {
    std::lock_guard lock(mutex_);
    sweep_locked(now_());
    auto it = jobs_.find(id);
    if (it == jobs_.end()) return std::nullopt;
    return view_of(*it->second);
}

JobStore::ChangeStatus JobStore::cancel(const std::string& id, WorkQueue& queue,
                                        std::optional<JobView>& view) {
    std::lock_guard lock(mutex_);
    sweep_locked(now_());
    auto it = jobs_.find(id);
    if (it == jobs_.end()) return ChangeStatus::kNotFound;
    Job& job = *it->second;
    if (job.state != JobState::kQueued && job.state != JobState::kRunning) {
        view = view_of(job);
        return ChangeStatus::kConflict;
    }
    // A queued item leaves the queue (its slot is free at once); a running one is asked to
    // stop at its next poll and its output, if any, is dropped by finish().
    // A removed item never runs: drop its task (and its admitted memory) now.
    if (queue.remove(job.work)) job.work->discard();
    job.work->control().request_cancel();
    job.state = JobState::kCanceled;
    job.finished_at = std::chrono::system_clock::now();
    job.error = api::canceled_problem();
    job.bytes = kJobOverhead;
    bytes_ += job.bytes;
    job.order = finished_order_.emplace(now_(), job.id);
    job.in_order = true;
    view = view_of(job);
    return ChangeStatus::kDone;
}

void JobStore::mark_fetched(const std::string& id) {
    std::lock_guard lock(mutex_);
    auto it = jobs_.find(id);
    if (it == jobs_.end() || !it->second->unfetched) return;
    it->second->unfetched = false;
    --unfetched_;
    if (on_fetched_) on_fetched_();
}

JobStore::ChangeStatus JobStore::forget(const std::string& id) {
    std::lock_guard lock(mutex_);
    sweep_locked(now_());
    auto it = jobs_.find(id);
    if (it == jobs_.end()) return ChangeStatus::kNotFound;
    if (it->second->state == JobState::kQueued || it->second->state == JobState::kRunning)
        return ChangeStatus::kConflict;
    erase_locked(id);
    return ChangeStatus::kDone;
}

void JobStore::erase_locked(const std::string& id) {
    auto it = jobs_.find(id);
    if (it == jobs_.end()) return;
    Job& job = *it->second;
    if (job.in_order) {
        finished_order_.erase(job.order);
        bytes_ -= job.bytes;
    }
    if (!job.key.empty()) {
        auto k = keys_.find(job.key);
        if (k != keys_.end() && k->second.second == id) keys_.erase(k);
    }
    const bool was_unfetched = job.unfetched;
    jobs_.erase(it);
    if (was_unfetched) {
        --unfetched_;
        if (on_fetched_) on_fetched_();
    }
}

void JobStore::sweep_locked(Clock::time_point now) {
    // Oldest finished first: expired ones, then as many as the memory cap needs.
    while (!finished_order_.empty()) {
        auto first = finished_order_.begin();
        if (first->first + ttl_ > now && bytes_ <= memory_cap_) break;
        erase_locked(std::string(first->second));
    }
}

void JobStore::sweep() {
    std::lock_guard lock(mutex_);
    sweep_locked(now_());
}

std::array<std::size_t, 5> JobStore::count_by_state() {
    std::lock_guard lock(mutex_);
    sweep_locked(now_());
    std::array<std::size_t, 5> counts{};
    for (const auto& [id, job] : jobs_) ++counts[static_cast<std::size_t>(job->state)];
    return counts;
}

std::uint64_t JobStore::result_bytes() {
    std::lock_guard lock(mutex_);
    return bytes_;
}

}  // namespace shadelab::server
