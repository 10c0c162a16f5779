// The memory budget (admission by estimated bytes, 503 + Retry-After at once, 413 for work that
// can never fit), and the documented defaults of every limit with its flag and environment
// variable.
#include "server/admission.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <functional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "server/config.h"
#include "server/openapi_document.h"
#include "tests/server/test_client.h"

namespace shadelab::server {
namespace {

using testing::Client;
using testing::Gate;
using testing::Reply;
using testing::RunningServer;
using testing::gated_config;

TEST(MemoryBudget, AdmitsUpToItsCapacityAllOrNothing) {
    MemoryBudget budget(100);
    EXPECT_TRUE(budget.try_acquire(60));
    EXPECT_FALSE(budget.try_acquire(41));  // would pass 100: nothing taken
    EXPECT_EQ(budget.used(), 60u);
    EXPECT_TRUE(budget.try_acquire(40));
    EXPECT_FALSE(budget.try_acquire(1));
    budget.release(60);
    EXPECT_EQ(budget.used(), 40u);
    EXPECT_FALSE(budget.try_acquire(101));
    EXPECT_TRUE(budget.try_acquire(60));
}

TEST(MemoryBudget, RetainedBytesCountAgainstIt) {
    std::uint64_t retained = 70;
    MemoryBudget budget(100, [&retained] { return retained; });
    EXPECT_FALSE(budget.try_acquire(31));
    EXPECT_TRUE(budget.try_acquire(30));
    EXPECT_EQ(budget.used(), 100u);
    EXPECT_EQ(budget.admitted(), 30u);
    retained = 0;
    EXPECT_TRUE(budget.try_acquire(70));
}

TEST(MemoryBudget, ReservationsGiveTheirBytesBack) {
    MemoryBudget budget(10);
    {
        auto a = Reservation::try_take(budget, 6);
        ASSERT_TRUE(a);
        EXPECT_FALSE(Reservation::try_take(budget, 5));
        auto copy = a;  // shared by the work item and the task
        a.reset();
        EXPECT_EQ(budget.used(), 6u);
    }
    EXPECT_EQ(budget.used(), 0u);
}

TEST(MemoryBudget, ConcurrentTakersNeverPassTheCapacity) {
    MemoryBudget budget(1000);
    std::atomic<std::uint64_t> peak{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([&] {
            for (int i = 0; i < 20000; ++i) {
                if (!budget.try_acquire(300)) continue;
                const std::uint64_t now = budget.admitted();
                std::uint64_t p = peak.load();
                while (now > p && !peak.compare_exchange_weak(p, now)) {
                }
                budget.release(300);
            }
        });
    for (auto& t : threads) t.join();
    EXPECT_LE(peak.load(), 1000u);
    EXPECT_EQ(budget.used(), 0u);
}

TEST(MemoryBudgetServer, WorkOverTheBudgetIs503AtOnceAndWorkOverAllOfItIs413) {
    auto gate = std::make_shared<Gate>();
    ServerConfig c = gated_config(gate);
    // A gated task is estimated at 64 KiB (api::Task::memory_bytes' floor): one fits, not two.
    c.memory_budget = 100 << 10;
    RunningServer server(std::move(c));
    int first = 0;
    std::thread holder([&] {
        Client k(server.port());
        first = k.post("/v1/fill", R"({"test":"gate"})").status;
    });
    ASSERT_TRUE(gate->wait_for_waiters(1));
    Client client(server.port());
    // Nothing queues behind the admitted work: the answer is 503 while it runs (a worker is
    // free: the budget, not the queue, refuses).
    const Reply busy = client.post("/v1/transform", R"({"test":"gate"})");
    EXPECT_EQ(busy.status, 503) << busy.body;
    EXPECT_EQ(busy.header("retry-after"), "1");
    EXPECT_NE(busy.body.find("memory budget"), std::string::npos) << busy.body;
    const Reply job = client.post("/v1/jobs", R"({"kind":"fill","request":{"test":"gate"}})");
    EXPECT_EQ(job.status, 503) << job.body;
    EXPECT_EQ(gate->started(), 1);
    // 200 x 200 pixels at 16 bytes: more than the whole budget, so retrying cannot help.
    const Reply huge = client.post("/v1/fill", R"({"test":"image","width":200,"height":200})");
    EXPECT_EQ(huge.status, 413) << huge.body;
    const auto metrics = client.get("/metrics").body;
    EXPECT_NE(metrics.find("shadelab_memory_budget_bytes 102400"), std::string::npos);
    gate->open();
    holder.join();
    EXPECT_EQ(first, 200);
    // The first run's bytes are given back once it has answered.
    EXPECT_EQ(client.post("/v1/transform", R"({"test":"doc"})").status, 200);
    EXPECT_NE(client.get("/metrics").body.find("shadelab_memory_admitted_bytes 0"),
              std::string::npos);
}

// ---- Defaults and their flags and environment variables --------------------------------------

struct Option {
    const char* flag;
    const char* env;
    const char* value;  ///< what the test sets
    std::function<bool(const ServerConfig&)> applied;
};

const std::vector<Option>& options() {
    using std::chrono::milliseconds;
    static const std::vector<Option> kOptions = {
        {"--host", "SHADELAB_HOST", "0.0.0.0", [](const ServerConfig& c) { return c.host == "0.0.0.0"; }},
        {"--port", "SHADELAB_PORT", "9", [](const ServerConfig& c) { return c.port == 9; }},
        {"--io-threads", "SHADELAB_IO_THREADS", "3", [](const ServerConfig& c) { return c.io_threads == 3; }},
        {"--workers", "SHADELAB_WORKERS", "5", [](const ServerConfig& c) { return c.workers == 5; }},
        {"--compute-threads", "SHADELAB_COMPUTE_THREADS", "6", [](const ServerConfig& c) { return c.compute_threads == 6; }},
        {"--simd", "SHADELAB_SIMD", "scalar", [](const ServerConfig& c) { return c.simd == core::Simd::kScalar; }},
        {"--queue-depth", "SHADELAB_QUEUE_DEPTH", "7", [](const ServerConfig& c) { return c.queue_depth == 7; }},
        {"--body-limit", "SHADELAB_BODY_LIMIT", "2MiB", [](const ServerConfig& c) { return c.body_limit == 2u << 20; }},
        {"--header-limit", "SHADELAB_HEADER_LIMIT", "4KiB", [](const ServerConfig& c) { return c.header_limit == 4u << 10; }},
        {"--url-limit", "SHADELAB_URL_LIMIT", "1000", [](const ServerConfig& c) { return c.url_limit == 1000; }},
        {"--header-timeout", "SHADELAB_HEADER_TIMEOUT", "1.5", [](const ServerConfig& c) { return c.header_timeout == milliseconds(1500); }},
        {"--body-timeout", "SHADELAB_BODY_TIMEOUT", "2", [](const ServerConfig& c) { return c.body_timeout == milliseconds(2000); }},
        {"--idle-timeout", "SHADELAB_IDLE_TIMEOUT", "3", [](const ServerConfig& c) { return c.idle_timeout == milliseconds(3000); }},
        {"--write-timeout", "SHADELAB_WRITE_TIMEOUT", "4", [](const ServerConfig& c) { return c.write_timeout == milliseconds(4000); }},
        {"--job-deadline", "SHADELAB_JOB_DEADLINE", "5", [](const ServerConfig& c) { return c.job_deadline == milliseconds(5000); }},
        {"--job-ttl", "SHADELAB_JOB_TTL", "6", [](const ServerConfig& c) { return c.job_ttl == milliseconds(6000); }},
        {"--job-memory", "SHADELAB_JOB_MEMORY", "8MiB", [](const ServerConfig& c) { return c.job_memory == 8u << 20; }},
        {"--memory-budget", "SHADELAB_MEMORY_BUDGET", "300MiB", [](const ServerConfig& c) { return c.memory_budget == 300u << 20; }},
        {"--drain-timeout", "SHADELAB_DRAIN_TIMEOUT", "7", [](const ServerConfig& c) { return c.drain_timeout == milliseconds(7000); }},
        {"--drain-linger", "SHADELAB_DRAIN_LINGER", "0", [](const ServerConfig& c) { return c.drain_linger == milliseconds(0); }},
        {"--max-dimension", "SHADELAB_MAX_DIMENSION", "100", [](const ServerConfig& c) { return c.limits.max_dimension == 100; }},
        {"--max-pixels", "SHADELAB_MAX_PIXELS", "1000", [](const ServerConfig& c) { return c.limits.max_pixels == 1000; }},
        {"--max-vertices", "SHADELAB_MAX_VERTICES", "11", [](const ServerConfig& c) { return c.limits.max_vertices == 11; }},
        {"--max-faces", "SHADELAB_MAX_FACES", "12", [](const ServerConfig& c) { return c.limits.max_faces == 12; }},
        {"--max-random-problems", "SHADELAB_MAX_RANDOM_PROBLEMS", "13", [](const ServerConfig& c) { return c.limits.max_random_problems == 13; }},
        {"--redis", "SHADELAB_REDIS", "redis://127.0.0.1:7/2", [](const ServerConfig& c) { return c.redis_url == "redis://127.0.0.1:7/2"; }},
        {"--redis-prefix", "SHADELAB_REDIS_PREFIX", "lab:", [](const ServerConfig& c) { return c.redis_prefix == "lab:"; }},
        {"--redis-visibility-timeout", "SHADELAB_REDIS_VISIBILITY_TIMEOUT", "2", [](const ServerConfig& c) { return c.redis_visibility_timeout == milliseconds(2000); }},
        {"--redis-queue-bytes", "SHADELAB_REDIS_QUEUE_BYTES", "1MiB", [](const ServerConfig& c) { return c.redis_queue_bytes == 1u << 20; }},
        {"--replica-id", "SHADELAB_REPLICA_ID", "r7", [](const ServerConfig& c) { return c.replica_id == "r7"; }},
        {"--cache-bytes", "SHADELAB_CACHE_BYTES", "0", [](const ServerConfig& c) { return c.cache_bytes == 0; }},
        {"--cache-fleet-bytes", "SHADELAB_CACHE_FLEET_BYTES", "5MiB", [](const ServerConfig& c) { return c.cache_fleet_bytes == 5u << 20; }},
        {"--cache-fleet-ttl", "SHADELAB_CACHE_FLEET_TTL", "9", [](const ServerConfig& c) { return c.cache_fleet_ttl == milliseconds(9000); }},
    };
    return kOptions;
}

ServerConfig parse(std::vector<std::string> args) {
    ServerConfig c;
    CLI::App app;
    add_server_options(app, c);
    std::reverse(args.begin(), args.end());  // CLI11 takes them back to front
    app.parse(args);
    return c;
}

TEST(ServerOptions, DefaultsAreTheDocumentedLimits) {
    const ServerConfig c = parse({});
    using std::chrono::milliseconds;
    // the v1 API's "Default limits", the README and server/README.md say these.
    EXPECT_EQ(c.host, "127.0.0.1");
    EXPECT_EQ(c.port, 8080);
    EXPECT_EQ(c.queue_depth, 64u);
    EXPECT_EQ(c.body_limit, 8u << 20);
    EXPECT_EQ(c.header_limit, 16u << 10);
    EXPECT_EQ(c.header_timeout, milliseconds(10'000));
    EXPECT_EQ(c.body_timeout, milliseconds(30'000));
    EXPECT_EQ(c.idle_timeout, milliseconds(30'000));
    EXPECT_EQ(c.write_timeout, milliseconds(30'000));
    EXPECT_EQ(c.job_deadline, milliseconds(30'000));
    EXPECT_EQ(c.job_ttl, milliseconds(600'000));
    EXPECT_EQ(c.job_memory, 512u << 20);
    EXPECT_EQ(c.memory_budget, 896u << 20);
    EXPECT_EQ(c.drain_timeout, milliseconds(30'000));
    EXPECT_EQ(c.drain_linger, milliseconds(10'000));  // below the drain timeout
    EXPECT_LT(c.drain_linger, c.drain_timeout);
    EXPECT_EQ(c.limits.max_dimension, 8192);
    EXPECT_EQ(c.limits.max_pixels, 16'777'216);
    EXPECT_EQ(c.limits.max_vertices, 2'000'000);
    EXPECT_EQ(c.limits.max_faces, 2'000'000);
    EXPECT_EQ(c.limits.max_random_problems, 100);
    EXPECT_TRUE(c.access_log);
    EXPECT_EQ(c.url_limit, 8u << 10);  // server/README.md
    EXPECT_EQ(c.io_threads, 0);        // 0: from the core count
    EXPECT_EQ(c.workers, 0);
    EXPECT_EQ(c.compute_threads, 0);
    EXPECT_EQ(c.simd, core::Simd::kAuto);
    // server/README.md, "Jobs in Redis" and the result cache.
    EXPECT_EQ(c.redis_url, "");  // jobs in this process
    EXPECT_EQ(c.redis_prefix, "shadelab:");
    EXPECT_EQ(c.redis_visibility_timeout, milliseconds(10'000));
    EXPECT_EQ(c.redis_queue_bytes, 256u << 20);
    EXPECT_EQ(c.replica_id, "");  // host:pid
    EXPECT_EQ(c.cache_bytes, 64u << 20);
    EXPECT_EQ(c.cache_fleet_bytes, 256u << 20);
    EXPECT_EQ(c.cache_fleet_ttl, milliseconds(3'600'000));
}

// What GET /openapi.json tells a client ("Limits (defaults; ...)" in info.description), each
// phrase against the field it names: the document and the code cannot drift apart.
TEST(ServerOptions, TheOpenApiDocumentStatesTheDefaults) {
    const ServerConfig c = parse({});
    using std::chrono::milliseconds;
    const std::string doc = nlohmann::json::parse(openapi_document())["info"]["description"]
                                .get<std::string>();
    const std::vector<std::pair<const char*, bool>> stated = {
        {"body 8 MiB", c.body_limit == 8u << 20},
        {"headers 16 KiB", c.header_limit == 16u << 10},
        {"header read 10 s", c.header_timeout == milliseconds(10'000)},
        {"body read 30 s", c.body_timeout == milliseconds(30'000)},
        {"idle keep-alive 30 s", c.idle_timeout == milliseconds(30'000)},
        {"width/height 1..8192", c.limits.max_dimension == 8192},
        {"width*height <= 16777216", c.limits.max_pixels == 16'777'216},
        {"2,000,000 vertices and faces",
         c.limits.max_vertices == 2'000'000 && c.limits.max_faces == 2'000'000},
        {"job deadline 30 s", c.job_deadline == milliseconds(30'000)},
        {"queue depth 64", c.queue_depth == 64u},
        {"finished jobs 10 minutes and 512 MiB",
         c.job_ttl == milliseconds(600'000) && c.job_memory == 512u << 20},
        {"`--memory-budget`, default 896 MiB", c.memory_budget == 896u << 20},
    };
    for (const auto& [phrase, holds] : stated) {
        EXPECT_NE(doc.find(phrase), std::string::npos) << "not in the document: " << phrase;
        EXPECT_TRUE(holds) << "the default differs from the document: " << phrase;
    }
}

// Every option of `shadelab serve` is in the table above (a new flag without a test of its
// mapping fails here) and has the environment variable of its name (README: `--port` /
// `SHADELAB_PORT`).
TEST(ServerOptions, EveryOptionIsTestedAndHasTheVariableOfItsName) {
    ServerConfig c;
    CLI::App app;
    add_server_options(app, c);
    std::set<std::string> tested = {"--access-log"};  // below: a flag pair and a boolean
    for (const Option& o : options()) tested.insert(o.flag);
    std::set<std::string> present;
    for (const CLI::Option* o : app.get_options()) {
        const std::string name = o->get_name();
        if (name == "--help") continue;
        present.insert(name);
        std::string env = "SHADELAB_" + name.substr(2);
        for (char& ch : env) ch = ch == '-' ? '_' : static_cast<char>(std::toupper(ch));
        EXPECT_EQ(o->get_envname(), env) << name;
    }
    EXPECT_EQ(present, tested);
}

TEST(ServerOptions, EveryFlagSetsItsField) {
    for (const Option& o : options()) {
        const ServerConfig c = parse({o.flag, o.value});
        EXPECT_TRUE(o.applied(c)) << o.flag;
        EXPECT_TRUE(o.applied(parse({std::string(o.flag) + "=" + o.value}))) << o.flag;
        EXPECT_FALSE(o.applied(parse({}))) << o.flag << ": the test value is the default";
    }
}

TEST(ServerOptions, EveryEnvironmentVariableSetsItsFieldAndTheFlagWins) {
    for (const Option& o : options()) {
        ASSERT_EQ(setenv(o.env, o.value, 1), 0);
        const ServerConfig from_env = parse({});
        EXPECT_TRUE(o.applied(from_env)) << o.env;
        unsetenv(o.env);
    }
    ASSERT_EQ(setenv("SHADELAB_QUEUE_DEPTH", "9", 1), 0);
    EXPECT_EQ(parse({"--queue-depth", "7"}).queue_depth, 7u);
    unsetenv("SHADELAB_QUEUE_DEPTH");
    ASSERT_EQ(setenv("SHADELAB_ACCESS_LOG", "0", 1), 0);
    EXPECT_FALSE(parse({}).access_log);
    unsetenv("SHADELAB_ACCESS_LOG");
    EXPECT_FALSE(parse({"--no-access-log"}).access_log);
    ASSERT_EQ(setenv("SHADELAB_ACCESS_LOG", "0", 1), 0);
    EXPECT_TRUE(parse({"--access-log"}).access_log);  // the flag wins here too
    unsetenv("SHADELAB_ACCESS_LOG");
}

TEST(ServerOptions, ValuesOutOfRangeAreRefused) {
    for (const auto& bad : std::vector<std::vector<std::string>>{
             {"--queue-depth", "0"}, {"--header-timeout", "0"}, {"--workers", "257"},
             {"--drain-linger", "-1"},
             {"--max-dimension", "0"}, {"--simd", "mmx"}, {"--body-limit", "lots"}}) {
        EXPECT_THROW(parse(bad), CLI::ParseError) << bad[0] << " " << bad[1];
    }
}

}  // namespace
}  // namespace shadelab::server
