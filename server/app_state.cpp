#include "server/app_state.h"

#include <stdexcept>

#include "server/events.h"
#include "server/redis_job_backend.h"
#include "server/thread_roles.h"

namespace shadelab::server {

namespace {

std::unique_ptr<RedisClient> make_redis(const ServerConfig& c) {
    if (c.redis_url.empty()) return nullptr;
    auto address = parse_redis_url(c.redis_url);
    if (!address) throw std::invalid_argument("--redis " + c.redis_url + ": " + address.error());
    return std::make_unique<RedisClient>(*address, std::chrono::milliseconds(500),
                                         std::chrono::milliseconds(2000));
}

ResultCache::Options cache_options(const ServerConfig& c) {
    ResultCache::Options o;
    o.local_bytes = c.cache_bytes;
    o.fleet_bytes = c.cache_fleet_bytes;
    o.fleet_ttl = c.cache_fleet_ttl;
    o.prefix = c.redis_prefix;
    return o;
}

}  // namespace

AppState::AppState(ServerConfig c)
    : config(std::move(c)),
      budget(config.memory_budget, [this] { return jobs ? jobs->retained_bytes() : 0; }),
      compute(static_cast<std::size_t>(config.compute_threads),
              [](std::size_t i) { enter_thread_role(ThreadRole::kCompute, i); }),
      redis(make_redis(config)),
      cache(cache_options(config), redis.get()),
      queue(config.queue_depth, config.workers, &compute, config.simd,
            [this] { idle.notify(); }) {
    if (redis) {
        auto backend = std::make_unique<RedisJobBackend>(config, *redis, queue, cache, metrics,
                                                          &budget);
        replica = backend->consumer();
        jobs = std::move(backend);
        // One event line a change of the connection, the readiness /readyz answers with.
        redis->on_state_change([this](bool up, const std::string& why) {
            nlohmann::ordered_json line = {{"event", up ? "redis_up" : "redis_down"},
                                           {"replica", replica}};
            if (up) line["reconnects"] = redis->reconnects();
            else line["error"] = why;
            print_event(line);
        });
    } else {
        jobs = std::make_unique<LocalJobBackend>(config.job_ttl, config.job_memory, queue,
                                                 config.job_deadline, [this] { idle.notify(); });
        replica = config.replica_id;
    }
}

AppState::~AppState() {
    if (jobs) jobs->stop();
    queue.join();
}

}  // namespace shadelab::server
