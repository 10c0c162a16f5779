#pragma once
/// \file
/// Asynchronous jobs (POST /v1/jobs): their states, progress, results, cancellation and
/// forgetting. Finished jobs are kept for a TTL and within a memory cap, the oldest finished
/// evicted first. `Idempotency-Key` maps a key and a request fingerprint to one job.

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "api/operation.h"
#include "server/execution.h"
#include "server/work_queue.h"

namespace shadelab::server {

enum class JobState { kQueued, kRunning, kSucceeded, kFailed, kCanceled };

/// "queued", "running", "succeeded", "failed", "canceled".
std::string_view job_state_name(JobState state);

/// A snapshot of one job, copied out under the store's lock.
struct JobView {
    std::string id;
    api::Kind kind = api::Kind::kRender;
    JobState state = JobState::kQueued;
    double progress = 0.0;
    std::chrono::system_clock::time_point created_at;
    std::optional<std::chrono::system_clock::time_point> started_at;
    std::optional<std::chrono::system_clock::time_point> finished_at;
    std::optional<api::Problem> error;
    std::shared_ptr<const WorkResult> result;  ///< set when succeeded
    std::string ran_by;  ///< the replica that finished it (Redis backend), else empty

    [[nodiscard]] bool finished() const noexcept {
        return state != JobState::kQueued && state != JobState::kRunning;
    }
    /// The status body of the v1 API: {"id","kind","status","progress","created_at","started_at",
    /// "finished_at","error","result_url"}.
    [[nodiscard]] nlohmann::json to_json() const;
};

class JobStore {
public:
    using Clock = std::chrono::steady_clock;
    /// The clock of the TTL (tests inject one they move by hand).
    using Now = std::function<Clock::time_point()>;

    /// `on_fetched` (if set) is called each time a result nobody fetched yet leaves that count
    /// (fetched, deleted or evicted), with the store's lock held: it may not call the store.
    JobStore(std::chrono::milliseconds ttl, std::uint64_t memory_cap, Now now = &Clock::now,
             std::function<void()> on_fetched = {});

    enum class SubmitStatus { kCreated, kReplayed, kKeyConflict, kOverloaded, kUnavailable };
    struct Submitted {
        SubmitStatus status;
        std::optional<JobView> job;
    };

    /// Creates a job for `task` and queues it on `queue` (deadline `deadline` from now).
    /// With an idempotency key: the same key and fingerprint returns the existing job
    /// (kReplayed); the same key with another fingerprint is kKeyConflict. kOverloaded when the
    /// queue refuses (nothing is kept).
    Submitted submit(api::Kind kind, std::shared_ptr<const api::Task> task, std::string etag,
                     api::PngOptions png, const std::string& idempotency_key,
                     const std::string& fingerprint, WorkQueue& queue,
                     std::chrono::milliseconds deadline);

    /// The job, or nullopt when unknown or expired.
    std::optional<JobView> get(const std::string& id);

    enum class ChangeStatus { kDone, kNotFound, kConflict, kUnavailable };
    /// Cancels a queued or running job (it becomes `canceled` at once; a running task is asked to
    /// stop). kConflict for a finished job.
    ChangeStatus cancel(const std::string& id, WorkQueue& queue, std::optional<JobView>& view);
    /// Forgets a finished job and frees its result. kConflict while queued or running.
    ChangeStatus forget(const std::string& id);

    /// The outcome of a finished job was delivered to a client: a succeeded job's result (GET
    /// .../result, 200 or 304), a failed job's error (its status or its result route). Nothing
    /// for an unknown or unfinished job, or a canceled one (the client that canceled knows).
    void mark_fetched(const std::string& id);
    /// Succeeded and failed jobs still kept whose outcome no client fetched yet (mark_fetched):
    /// the drain lingers for them. Lock-free (read under the drain's own mutex).
    [[nodiscard]] std::size_t unfetched() const noexcept { return unfetched_.load(); }

    /// Drops expired jobs and enforces the memory cap. Called on every access and by a timer.
    void sweep();

    /// Jobs by state, for /metrics.
    [[nodiscard]] std::array<std::size_t, 5> count_by_state();
    /// Bytes of results held.
    [[nodiscard]] std::uint64_t result_bytes();

private:
    struct Job;
    void finish(const std::shared_ptr<Job>& job, WorkOutcome outcome);
    void erase_locked(const std::string& id);
    void sweep_locked(Clock::time_point now);
    std::string new_id_locked();
    static JobView view_of(const Job& job);

    const std::chrono::milliseconds ttl_;
    const std::uint64_t memory_cap_;
    const Now now_;
    const std::function<void()> on_fetched_;
    std::mutex mutex_;
    std::unordered_map<std::string, std::shared_ptr<Job>> jobs_;
    /// Finished jobs in the order they finished: eviction takes the front.
    std::multimap<Clock::time_point, std::string> finished_order_;
    std::unordered_map<std::string, std::pair<std::string, std::string>> keys_;  ///< key -> (fp, id)
    std::uint64_t bytes_ = 0;
    /// Jobs whose `unfetched` is set; changed under mutex_, read without it.
    std::atomic<std::size_t> unfetched_{0};
    std::mt19937_64 rng_;
};

/// RFC 3339 UTC with milliseconds: "2026-12-15T02:28:38.123Z".
std::string rfc3339(std::chrono::system_clock::time_point t);

}  // namespace shadelab::server
