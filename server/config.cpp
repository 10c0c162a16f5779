#include "server/config.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <thread>

namespace shadelab::server {

namespace {

/// The environment variable of a flag: SHADELAB_ and its long name in upper case, dashes as
/// underscores (`--body-limit`: SHADELAB_BODY_LIMIT); of a pair ("--a,!--no-a") the first name.
std::string env_of(const std::string& flag) {
    std::string env = "SHADELAB_";
    for (const char ch : flag.substr(2, flag.find(',') - 2))
        env += ch == '-' ? '_' : static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    return env;
}

/// An option read from `flag` or its environment variable (env_of).
template <class T>
CLI::Option* add_env(CLI::App& command, const std::string& flag, T& target,
                     const std::string& help) {
    return command.add_option(flag, target, help)->envname(env_of(flag));
}

/// add_env, with the default (the value of `target` now) shown in --help.
template <class T>
CLI::Option* add_value(CLI::App& command, const std::string& flag, T& target,
                       const std::string& help) {
    return add_env(command, flag, target, help)->capture_default_str();
}

/// A byte count, suffixes allowed (`--body-limit 8MiB`).
template <class Bytes>
void add_size(CLI::App& command, const std::string& flag, Bytes& target,
              const std::string& help) {
    add_value(command, flag, target, help)->transform(CLI::AsSizeValue(false));
}

/// A duration option in seconds (fractions allowed: `--header-timeout 0.2`), at least `least`.
void add_seconds(CLI::App& command, const std::string& flag, std::chrono::milliseconds& target,
                 const std::string& help, double least = 0.001) {
    command
        .add_option_function<double>(
            flag,
            [&target](double value) {
                target = std::chrono::milliseconds(std::llround(value * 1000.0));
            },
            help + " (seconds)")
        ->envname(env_of(flag))
        ->check(CLI::Range(least, 86'400.0))
        ->default_str(CLI::detail::to_string(static_cast<double>(target.count()) / 1000.0));
}

}  // namespace

void add_server_options(CLI::App& command, ServerConfig& c) {
    add_value(command, "--host", c.host, "listen address");
    add_value(command, "--port", c.port, "listen port; 0 picks an ephemeral one");
    add_value(command, "--io-threads", c.io_threads, "I/O threads (0: from the core count)")
        ->check(CLI::Range(0, 256));
    add_value(command, "--workers", c.workers, "worker threads (0: from the core count)")
        ->check(CLI::Range(0, 256));
    add_value(command, "--compute-threads", c.compute_threads,
              "threads of the one pool every render runs on (0: the core count)")
        ->check(CLI::Range(0, 256));
    add_env(command, "--simd", c.simd,
            "the renderer's loops: auto (the widest this CPU runs), avx2 (sse2 on a CPU "
            "without it), sse2 or scalar (the reference); all give the same bytes")
        ->transform(CLI::CheckedTransformer(
            std::map<std::string, core::Simd>{{"auto", core::Simd::kAuto},
                                              {"avx2", core::Simd::kAvx2},
                                              {"sse2", core::Simd::kSse2},
                                              {"scalar", core::Simd::kScalar}},
            CLI::ignore_case))
        ->default_str("auto");
    add_value(command, "--queue-depth", c.queue_depth, "work items waiting for a worker")
        ->check(CLI::Range(1, 1'000'000));
    add_size(command, "--body-limit", c.body_limit, "request body bytes (suffixes KiB, MiB)");
    add_size(command, "--header-limit", c.header_limit, "request header bytes, all together");
    add_size(command, "--url-limit", c.url_limit,
             "bytes of the request target of the GET image routes (414 past it: POST instead)");
    add_seconds(command, "--header-timeout", c.header_timeout,
                "a request's header must arrive within this time of its first byte");
    add_seconds(command, "--body-timeout", c.body_timeout,
                "a request's body must arrive within this time of its header");
    add_seconds(command, "--idle-timeout", c.idle_timeout,
                "an idle keep-alive connection is closed after this time");
    add_seconds(command, "--write-timeout", c.write_timeout,
                "a response must be written within this time");
    add_seconds(command, "--job-deadline", c.job_deadline,
                "work must finish within this time of its submission (504 past it)");
    add_seconds(command, "--job-ttl", c.job_ttl, "finished jobs are kept this long");
    add_size(command, "--job-memory", c.job_memory, "bytes of finished job results kept");
    add_size(command, "--memory-budget", c.memory_budget,
             "bytes of admitted work and kept results together (503 past it)");
    add_seconds(command, "--drain-timeout", c.drain_timeout,
                "on SIGTERM/SIGINT, running and queued work may finish within this time");
    add_seconds(command, "--drain-linger", c.drain_linger,
                "then, embedded jobs: wait at most this long for clients to fetch the finished "
                "jobs' results (0: exit at once; within --drain-timeout; not with --redis)",
                0.0);
    add_value(command, "--max-dimension", c.limits.max_dimension, "width and height 1..N")
        ->check(CLI::Range(1, 1 << 20));
    add_value(command, "--max-pixels", c.limits.max_pixels, "width * height")
        ->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 40));
    add_value(command, "--max-vertices", c.limits.max_vertices, "vertices per request")
        ->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 40));
    add_value(command, "--max-faces", c.limits.max_faces, "faces per request")
        ->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 40));
    add_value(command, "--max-random-problems", c.limits.max_random_problems,
              "largest `count` of random problem sets")
        ->check(CLI::Range(1, 100'000));
    // No default shown: empty, and a Redis URL may carry a password.
    add_env(command, "--redis", c.redis_url,
            "keep jobs in Redis (redis://[:password@]host[:port][/db]) so that any "
            "replica serves any job; empty: in this process");
    add_value(command, "--redis-prefix", c.redis_prefix, "prefix of every Redis key");
    add_seconds(command, "--redis-visibility-timeout", c.redis_visibility_timeout,
                "a Redis job without a heartbeat this long is run again by another replica");
    add_size(command, "--redis-queue-bytes", c.redis_queue_bytes,
             "request bytes of unfinished Redis jobs, all replicas together (503 past it)");
    add_env(command, "--replica-id", c.replica_id,
            "this replica's name (X-Shadelab-Replica header, Redis consumer); "
            "default host:pid");
    add_size(command, "--cache-bytes", c.cache_bytes,
             "in-process result cache (LRU) bytes; 0 disables the cache");
    add_size(command, "--cache-fleet-bytes", c.cache_fleet_bytes,
             "bytes of the result cache's Redis tier (with --redis)");
    add_seconds(command, "--cache-fleet-ttl", c.cache_fleet_ttl,
                "entries of the cache's Redis tier are kept this long");
    const std::string access_log = "--access-log,!--no-access-log";
    command
        .add_flag(access_log, c.access_log, "one JSON line per request on stdout (default on)")
        ->envname(env_of(access_log));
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
