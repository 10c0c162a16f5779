#include "server/config.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <thread>

namespace shadelab::server {

namespace {

/// A duration option in seconds (fractions allowed: `--header-timeout 0.2`).
template <class Bytes>
void add_size(CLI::App& command, const std::string& name, const std::string& env, Bytes& target,
              const std::string& help) {
    command.add_option(name, target, help)
        ->envname(env)
        ->transform(CLI::AsSizeValue(false))
        ->capture_default_str();
}

void add_seconds(CLI::App& command, const std::string& name, const std::string& env,
                 std::chrono::milliseconds& target, const std::string& help) {
    auto seconds = std::make_shared<double>(static_cast<double>(target.count()) / 1000.0);
    command
        .add_option_function<double>(
            name,
            [&target](double value) {
                target = std::chrono::milliseconds(std::llround(value * 1000.0));
            },
            help + " (seconds)")
        ->envname(env)
        ->check(CLI::Range(0.001, 86'400.0))
        ->default_str(CLI::detail::to_string(*seconds));
}

}  // namespace

void add_server_options(CLI::App& command, ServerConfig& c) {
    command.add_option("--host", c.host, "listen address")
        ->envname("SHADELAB_HOST")
        ->capture_default_str();
    command.add_option("--port", c.port, "listen port; 0 picks an ephemeral one")
        ->envname("SHADELAB_PORT")
        ->capture_default_str();
    command.add_option("--io-threads", c.io_threads, "I/O threads (0: from the core count)")
        ->envname("SHADELAB_IO_THREADS")
        ->check(CLI::Range(0, 256))
        ->capture_default_str();
    command.add_option("--workers", c.workers, "worker threads (0: from the core count)")
        ->envname("SHADELAB_WORKERS")
        ->check(CLI::Range(0, 256))
        ->capture_default_str();
    command.add_option("--compute-threads", c.compute_threads,
                       "threads of the one pool every render runs on (0: the core count)")
        ->envname("SHADELAB_COMPUTE_THREADS")
        ->check(CLI::Range(0, 256))
        ->capture_default_str();
    command
        .add_option("--simd", c.simd,
                    "the renderer's loops: auto (the widest this CPU runs), avx2 (sse2 on a CPU "
                    "without it), sse2 or scalar (the reference); all give the same bytes")
        ->envname("SHADELAB_SIMD")
        ->transform(CLI::CheckedTransformer(
            std::map<std::string, core::Simd>{{"auto", core::Simd::kAuto},
                                              {"avx2", core::Simd::kAvx2},
                                              {"sse2", core::Simd::kSse2},
                                              {"scalar", core::Simd::kScalar}},
            CLI::ignore_case))
        ->default_str("auto");
    command.add_option("--queue-depth", c.queue_depth, "work items waiting for a worker")
        ->envname("SHADELAB_QUEUE_DEPTH")
        ->check(CLI::Range(1, 1'000'000))
        ->capture_default_str();
    add_size(command, "--body-limit", "SHADELAB_BODY_LIMIT", c.body_limit, "request body bytes (suffixes KiB, MiB)");
    add_size(command, "--header-limit", "SHADELAB_HEADER_LIMIT", c.header_limit, "request header bytes, all together");
    add_size(command, "--url-limit", "SHADELAB_URL_LIMIT", c.url_limit,
             "bytes of the request target of the GET image routes (414 past it: POST instead)");
    add_seconds(command, "--header-timeout", "SHADELAB_HEADER_TIMEOUT", c.header_timeout,
                "a request's header must arrive within this time of its first byte");
    add_seconds(command, "--body-timeout", "SHADELAB_BODY_TIMEOUT", c.body_timeout,
                "a request's body must arrive within this time of its header");
    add_seconds(command, "--idle-timeout", "SHADELAB_IDLE_TIMEOUT", c.idle_timeout,
                "an idle keep-alive connection is closed after this time");
    add_seconds(command, "--write-timeout", "SHADELAB_WRITE_TIMEOUT", c.write_timeout,
                "a response must be written within this time");
    add_seconds(command, "--job-deadline", "SHADELAB_JOB_DEADLINE", c.job_deadline,
                "work must finish within this time of its submission (504 past it)");
    add_seconds(command, "--job-ttl", "SHADELAB_JOB_TTL", c.job_ttl,
                "finished jobs are kept this long");
    add_size(command, "--job-memory", "SHADELAB_JOB_MEMORY", c.job_memory, "bytes of finished job results kept");
    add_size(command, "--memory-budget", "SHADELAB_MEMORY_BUDGET", c.memory_budget,
             "bytes of admitted work and kept results together (503 past it)");
    add_seconds(command, "--drain-timeout", "SHADELAB_DRAIN_TIMEOUT", c.drain_timeout,
                "on SIGTERM/SIGINT, running and queued work may finish within this time");
    command.add_option("--max-dimension", c.limits.max_dimension, "width and height 1..N")
        ->envname("SHADELAB_MAX_DIMENSION")
        ->check(CLI::Range(1, 1 << 20))
        ->capture_default_str();
    command.add_option("--max-pixels", c.limits.max_pixels, "width * height")
        ->envname("SHADELAB_MAX_PIXELS")
        ->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 40))
        ->capture_default_str();
    command.add_option("--max-vertices", c.limits.max_vertices, "vertices per request")
        ->envname("SHADELAB_MAX_VERTICES")
        ->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 40))
        ->capture_default_str();
    command.add_option("--max-faces", c.limits.max_faces, "faces per request")
        ->envname("SHADELAB_MAX_FACES")
        ->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 40))
        ->capture_default_str();
    command
        .add_option("--max-random-problems", c.limits.max_random_problems,
                    "largest `count` of random problem sets")
        ->envname("SHADELAB_MAX_RANDOM_PROBLEMS")
        ->check(CLI::Range(1, 100'000))
        ->capture_default_str();
    command.add_option("--redis", c.redis_url,
                       "keep jobs in Redis (redis://[:password@]host[:port][/db]) so that any "
                       "replica serves any job; empty: in this process")
        ->envname("SHADELAB_REDIS");
    command.add_option("--redis-prefix", c.redis_prefix, "prefix of every Redis key")
        ->envname("SHADELAB_REDIS_PREFIX")
        ->capture_default_str();
    add_seconds(command, "--redis-visibility-timeout", "SHADELAB_REDIS_VISIBILITY_TIMEOUT",
                c.redis_visibility_timeout,
                "a Redis job without a heartbeat this long is run again by another replica");
    add_size(command, "--redis-queue-bytes", "SHADELAB_REDIS_QUEUE_BYTES", c.redis_queue_bytes,
             "request bytes of unfinished Redis jobs, all replicas together (503 past it)");
    command.add_option("--replica-id", c.replica_id,
                       "this replica's name (X-Shadelab-Replica header, Redis consumer); "
                       "default host:pid")
        ->envname("SHADELAB_REPLICA_ID");
    add_size(command, "--cache-bytes", "SHADELAB_CACHE_BYTES", c.cache_bytes,
             "in-process result cache (LRU) bytes; 0 disables the cache");
    add_size(command, "--cache-fleet-bytes", "SHADELAB_CACHE_FLEET_BYTES", c.cache_fleet_bytes,
             "bytes of the result cache's Redis tier (with --redis)");
    add_seconds(command, "--cache-fleet-ttl", "SHADELAB_CACHE_FLEET_TTL", c.cache_fleet_ttl,
                "entries of the cache's Redis tier are kept this long");
    command
        .add_flag("--access-log,!--no-access-log", c.access_log,
                  "one JSON line per request on stdout (default on)")
        ->envname("SHADELAB_ACCESS_LOG");
}

void resolve_thread_counts(ServerConfig& c) {
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    // Rendering is CPU-bound: one worker per core. I/O is light (parsing, PNG bytes out): a
    // quarter of the cores, but at least two: with one, small requests (/v1/transform) queue
    // behind the I/O thread (on 2 cores under wrk -c64, 2 I/O threads gave 23,300-25,300 req/s
    // and p99 4.8-5.2 ms against 19,200-23,000 and 4.5-7.2 ms; idle I/O threads cost nothing).
    if (c.workers <= 0) c.workers = cores;
    if (c.compute_threads <= 0) c.compute_threads = cores;
    if (c.io_threads <= 0) c.io_threads = std::max(2, cores / 4);
}

}  // namespace shadelab::server
