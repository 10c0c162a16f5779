#pragma once
/// \file
/// What every session and route shares: the configuration, the work queue, the jobs, the
/// result cache, the metrics, the drain flag. Owned by Server; lives until the last session has
/// ended.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string_view>

#include "core/common/thread_pool.h"
#include "server/access_log.h"
#include "server/admission.h"
#include "server/config.h"
#include "server/job_backend.h"
#include "server/metrics.h"
#include "server/redis_client.h"
#include "server/result_cache.h"
#include "server/work_queue.h"

namespace shadelab::server {

/// The header every response carries with the service version.
inline constexpr std::string_view kVersionHeader = "X-Shadelab-Version";
/// With --redis (or --replica-id), the replica that answered; on a job's result, the one that
/// ran it is in X-Shadelab-Ran-By.
inline constexpr std::string_view kReplicaHeader = "X-Shadelab-Replica";

/// Wakes the drain's wait (Server::wait_drained) when the server may have become idle: the last
/// request in flight was answered, the work queue ran dry, or the last finished job nobody had
/// fetched was fetched, deleted or evicted. The waiter checks its condition under the mutex and
/// notify() takes it after the change, so no change is missed.
class IdleSignal {
public:
    /// After the change (an atomic or another mutex's state): never called with a mutex held
    /// that the waiter's condition takes (the queue's). The job store's count is an atomic, so
    /// the store notifies under its own lock.
    void notify() {
        { std::lock_guard lock(mutex_); }
        changed_.notify_all();
    }
    /// Waits until `done()` (checked under the mutex) or `deadline`; the last value of done().
    template <class Pred>
    bool wait_until(std::chrono::steady_clock::time_point deadline, Pred done) {
        std::unique_lock lock(mutex_);
        return changed_.wait_until(lock, deadline, done);
    }

private:
    std::mutex mutex_;
    std::condition_variable changed_;
};

struct AppState {
    /// Throws std::invalid_argument for a --redis URL that does not parse.
    explicit AppState(ServerConfig c);
    /// Stops the job backend's threads before the workers are joined.
    ~AppState();
    AppState(const AppState&) = delete;
    AppState& operator=(const AppState&) = delete;

    const ServerConfig config;
    /// Before `jobs` and `queue`: their work items hold reservations of it. Results kept in
    /// this process count (the embedded backend's; Redis keeps its results elsewhere).
    MemoryBudget budget;
    /// The one pool that runs the parallel loops of every render: however many workers render
    /// at once, at most compute_threads threads compute (the workers wait on it).
    core::ThreadPool compute;
    /// Set with --redis: jobs and the cache's fleet tier.
    std::unique_ptr<RedisClient> redis;
    ResultCache cache;
    Metrics metrics;
    /// Before `queue`: the workers' closures point into it (the queue is joined first).
    std::unique_ptr<JobBackend> jobs;
    /// Before `queue`, which notifies it when it runs dry; sessions when in_flight drops to 0;
    /// the embedded job store when a result is fetched (its callback, set in the constructor).
    IdleSignal idle;
    WorkQueue queue;
    /// The replica's name for X-Shadelab-Replica ("" when neither --redis nor --replica-id).
    std::string replica;
    std::atomic<bool> draining{false};
    /// Requests read and not yet answered (the drain waits for them).
    std::atomic<std::int64_t> in_flight{0};
    std::atomic<std::uint64_t> connections_accepted{0};
    std::atomic<std::int64_t> connections_open{0};
    /// The access-log lines on stdout.
    AccessLog access_log{stdout};
};

}  // namespace shadelab::server
