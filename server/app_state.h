#pragma once
/// \file
/// What every session and route shares: the configuration, the work queue, the jobs, the
/// result cache, the metrics, the drain flag. Owned by Server; lives until the last session has
/// ended.

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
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
