// Jobs (POST /v1/jobs and /v1/jobs/{id}...) against the real server: the status body, progress,
// Retry-After, result, 409s, cancel of queued and running work, DELETE, TTL and memory-cap
// eviction, Idempotency-Key, and async result == synchronous answer.
#include "server/server.h"

#include <atomic>
#include <condition_variable>
#include <future>
#include <mutex>
#include <regex>
#include <thread>

#include <gtest/gtest.h>

#include "server/job_store.h"
#include "server/work_queue.h"
#include "tests/server/test_client.h"

namespace shadelab::server {
namespace {

using testing::Client;
using testing::Gate;
using testing::GatedServerTest;
using testing::Reply;
using testing::RunningServer;
using testing::gated_config;
using testing::timed_drain;
using testing::timed_drain_async;

std::string job_body(const std::string& kind, const std::string& request) {
    return R"({"kind":")" + kind + R"(","request":)" + request + "}";
}

bool is_rfc3339_utc(const nlohmann::json& v) {
    static const std::regex kPattern(R"(\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}(\.\d+)?Z)");
    return v.is_string() && std::regex_match(v.get<std::string>(), kPattern);
}

class JobsTest : public GatedServerTest {
protected:
    std::string submit(const std::string& kind, const std::string& request,
                       const testing::Headers& headers = {}) {
        const Reply r = client_.post("/v1/jobs", job_body(kind, request), headers);
        EXPECT_EQ(r.status, 202) << r.body;
        return r.json().value("id", "");
    }
    void TearDown() override { gate_->open(); }
};

TEST_F(JobsTest, SubmitAnswers202WithLocationAndTheStatusBody) {
    const Reply r = client_.post("/v1/jobs", job_body("fill", R"({"test":"gate"})"));
    ASSERT_EQ(r.status, 202) << r.body;
    const auto j = r.json();
    const std::string id = j["id"];
    EXPECT_EQ(r.header("location"), "/v1/jobs/" + id);
    EXPECT_EQ(j["kind"], "fill");
    EXPECT_TRUE(j["status"] == "queued" || j["status"] == "running");
    for (const char* key : {"id", "kind", "status", "progress", "created_at", "started_at",
                            "finished_at", "error", "result_url"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_TRUE(is_rfc3339_utc(j["created_at"])) << j;
    EXPECT_TRUE(j["finished_at"].is_null());
    EXPECT_TRUE(j["error"].is_null());
    EXPECT_TRUE(j["result_url"].is_null());
    EXPECT_EQ(r.header("retry-after"), "1");
}

TEST_F(JobsTest, RunningJobReportsProgressAndRetryAfterThenSucceeds) {
    const std::string id = submit("fill", R"({"test":"gate"})");
    ASSERT_TRUE(gate_->wait_for_waiters(1));
    Reply r = client_.get("/v1/jobs/" + id);
    ASSERT_EQ(r.status, 200);
    EXPECT_EQ(r.json()["status"], "running");
    EXPECT_DOUBLE_EQ(r.json()["progress"].get<double>(), 0.5);
    EXPECT_TRUE(is_rfc3339_utc(r.json()["started_at"]));
    EXPECT_EQ(r.header("retry-after"), "1");
    // Result before it is done: 409.
    const Reply early = client_.get("/v1/jobs/" + id + "/result");
    EXPECT_EQ(early.status, 409);
    EXPECT_EQ(early.header("content-type"), "application/problem+json");

    gate_->open();
    const auto done = testing::wait_for_job(client_, id, {"succeeded", "failed"});
    ASSERT_EQ(done["status"], "succeeded") << done;
    EXPECT_EQ(done["progress"], 1.0);
    EXPECT_EQ(done["result_url"], "/v1/jobs/" + id + "/result");
    EXPECT_TRUE(is_rfc3339_utc(done["finished_at"]));
    EXPECT_LE(done["created_at"].get<std::string>(), done["started_at"].get<std::string>());
    EXPECT_LE(done["started_at"].get<std::string>(), done["finished_at"].get<std::string>());
    r = client_.get("/v1/jobs/" + id);
    EXPECT_FALSE(r.has("retry-after"));
    const Reply result = client_.get("/v1/jobs/" + id + "/result");
    EXPECT_EQ(result.status, 200);
    EXPECT_EQ(result.header("content-type"), "image/png");
}

TEST_F(JobsTest, AsyncResultEqualsTheSyncAnswerByteForByteWithTheSameEtag) {
    for (const std::string& kind : std::vector<std::string>{"fill", "render"}) {
        const std::string request = R"({"test":"image","width":17,"height":9})";
        const Reply sync = client_.post("/v1/" + kind, request);
        ASSERT_EQ(sync.status, 200);
        const std::string id = submit(kind, R"({ "height": 9, "width": 17, "test": "image" })");
        ASSERT_EQ(testing::wait_for_job(client_, id, {"succeeded", "failed"})["status"],
                  "succeeded");
        const Reply result = client_.get("/v1/jobs/" + id + "/result");
        ASSERT_EQ(result.status, 200);
        EXPECT_EQ(result.body, sync.body);
        EXPECT_EQ(result.header("etag"), sync.header("etag"));
        // If-None-Match: 304 without a body, with the tag; weak form and lists match too.
        for (const std::string& inm : {sync.header("etag"), "W/" + sync.header("etag"),
                                      "\"other\", " + sync.header("etag"), std::string("*")}) {
            const Reply cached =
                client_.get("/v1/jobs/" + id + "/result", {{"If-None-Match", inm}});
            EXPECT_EQ(cached.status, 304) << inm;
            EXPECT_TRUE(cached.body.empty());
            EXPECT_FALSE(cached.has("content-length"));  // RFC 9110 8.6: none on a 304
            EXPECT_EQ(cached.header("etag"), sync.header("etag"));
        }
        EXPECT_EQ(client_.get("/v1/jobs/" + id + "/result", {{"If-None-Match", "\"nope\""}}).status,
                  200);
        // The JSON envelope of the job equals the synchronous envelope's image.
        const Reply env = client_.get("/v1/jobs/" + id + "/result", {{"Accept", "application/json"}});
        const Reply sync_env = client_.post("/v1/" + kind, request, {{"Accept", "application/json"}});
        EXPECT_EQ(env.json()["png_base64"], sync_env.json()["png_base64"]);
        EXPECT_EQ(env.header("etag"), sync_env.header("etag"));
    }
}

TEST_F(JobsTest, JsonJobResultIsTheDocument) {
    const std::string id = submit("check", R"({"test":"doc"})");
    ASSERT_EQ(testing::wait_for_job(client_, id, {"succeeded"})["status"], "succeeded");
    const Reply result = client_.get("/v1/jobs/" + id + "/result");
    EXPECT_EQ(result.status, 200);
    EXPECT_EQ(result.json(), client_.post("/v1/check", R"({"test":"doc"})").json());
}

TEST_F(JobsTest, InvalidJobIs422AtOnceNotAFailedJob) {
    Reply r = client_.post("/v1/jobs", job_body("fill", R"({"test":"image","width":0})"));
    EXPECT_EQ(r.status, 422);
    ASSERT_FALSE(r.json()["errors"].empty());
    EXPECT_EQ(r.json()["errors"][0]["pointer"], "/request/width");
    r = client_.post("/v1/jobs", R"({"kind":"paint","request":{}})");
    EXPECT_EQ(r.status, 422);
    EXPECT_EQ(r.json()["errors"][0]["pointer"], "/kind");
    r = client_.post("/v1/jobs", R"({"kind":"fill"})");
    EXPECT_EQ(r.status, 422);
    EXPECT_EQ(r.json()["errors"][0]["pointer"], "/request");
    r = client_.post("/v1/jobs", R"({"kind":"fill","request":{"test":"doc"},"priority":1})");
    EXPECT_EQ(r.status, 422);
    EXPECT_EQ(r.json()["errors"][0]["pointer"], "/priority");
    EXPECT_EQ(client_.post("/v1/jobs", "[1,2]").status, 422);
    EXPECT_EQ(client_.post("/v1/jobs", "{").status, 400);
    EXPECT_EQ(client_.post("/v1/jobs", "{}", {{"Content-Type", "text/plain"}}).status, 415);
    // Nothing was created.
    const std::string metrics = client_.get("/metrics").body;
    EXPECT_NE(metrics.find("shadelab_jobs{state=\"failed\"} 0"), std::string::npos);
}

TEST_F(JobsTest, UnknownJobIs404Everywhere) {
    for (const Reply& r :
         {client_.get("/v1/jobs/deadbeef"), client_.get("/v1/jobs/deadbeef/result"),
          client_.post("/v1/jobs/deadbeef/cancel", ""),
          client_.request(http::verb::delete_, "/v1/jobs/deadbeef")}) {
        EXPECT_EQ(r.status, 404);
        EXPECT_EQ(r.header("content-type"), "application/problem+json");
    }
}

TEST_F(JobsTest, CancelRunningJobStopsItAndFreesTheWorker) {
    ServerConfig c = gated_config(gate_);
    c.workers = 1;
    RunningServer one(std::move(c));
    Client k(one.port());
    const std::string id = k.post("/v1/jobs", job_body("render", R"({"test":"gate"})")).json()["id"];
    ASSERT_TRUE(gate_->wait_for_waiters(1));
    const Reply canceled = k.post("/v1/jobs/" + id + "/cancel", "");
    ASSERT_EQ(canceled.status, 200) << canceled.body;
    EXPECT_EQ(canceled.json()["status"], "canceled");
    EXPECT_TRUE(is_rfc3339_utc(canceled.json()["finished_at"]));
    // The task saw the cancel (the gate is still closed) and the worker is free.
    ASSERT_TRUE(gate_->wait_for_no_waiters());
    EXPECT_EQ(k.post("/v1/transform", R"({"test":"doc"})").status, 200);
    EXPECT_EQ(k.get("/v1/jobs/" + id).json()["status"], "canceled");
    EXPECT_EQ(k.get("/v1/jobs/" + id + "/result").status, 409);
    // Cancel of a finished job: 409, the status resource tells what happened.
    EXPECT_EQ(k.post("/v1/jobs/" + id + "/cancel", "").status, 409);
}

TEST_F(JobsTest, CancelQueuedJobFreesItsQueueSlot) {
    ServerConfig c = gated_config(gate_);
    c.workers = 1;
    c.queue_depth = 1;
    RunningServer one(std::move(c));
    Client k(one.port());
    const std::string running =
        k.post("/v1/jobs", job_body("render", R"({"test":"gate"})")).json()["id"];
    ASSERT_TRUE(gate_->wait_for_waiters(1));
    const std::string queued =
        k.post("/v1/jobs", job_body("render", R"({"test":"gate"})")).json()["id"];
    EXPECT_EQ(k.get("/v1/jobs/" + queued).json()["status"], "queued");
    EXPECT_EQ(k.get("/v1/jobs/" + queued).json()["progress"], 0.0);
    EXPECT_EQ(k.post("/v1/jobs", job_body("render", R"({"test":"gate"})")).status, 503);
    EXPECT_EQ(k.post("/v1/jobs/" + queued + "/cancel", "").json()["status"], "canceled");
    // The slot is free at once.
    const Reply next = k.post("/v1/jobs", job_body("check", R"({"test":"doc"})"));
    EXPECT_EQ(next.status, 202);
    gate_->open();
    EXPECT_EQ(testing::wait_for_job(k, running, {"succeeded"})["status"], "succeeded");
    EXPECT_EQ(testing::wait_for_job(k, next.json()["id"], {"succeeded"})["status"], "succeeded");
    EXPECT_EQ(gate_->started(), 1);  // the canceled queued job never ran
}

TEST_F(JobsTest, DeleteForgetsAFinishedJobAnd409sARunningOne) {
    const std::string id = submit("fill", R"({"test":"gate"})");
    ASSERT_TRUE(gate_->wait_for_waiters(1));
    EXPECT_EQ(client_.request(http::verb::delete_, "/v1/jobs/" + id).status, 409);
    gate_->open();
    ASSERT_EQ(testing::wait_for_job(client_, id, {"succeeded"})["status"], "succeeded");
    EXPECT_EQ(client_.request(http::verb::delete_, "/v1/jobs/" + id).status, 204);
    EXPECT_EQ(client_.get("/v1/jobs/" + id).status, 404);
    EXPECT_EQ(client_.get("/v1/jobs/" + id + "/result").status, 404);
    EXPECT_EQ(client_.request(http::verb::delete_, "/v1/jobs/" + id).status, 404);
}

TEST_F(JobsTest, JobPastItsDeadlineFailsWith504Problem) {
    ServerConfig c = gated_config(gate_);
    c.job_deadline = std::chrono::milliseconds(150);
    RunningServer strict(std::move(c));
    Client k(strict.port());
    const std::string id = k.post("/v1/jobs", job_body("render", R"({"test":"gate"})")).json()["id"];
    const auto j = testing::wait_for_job(k, id, {"failed", "succeeded", "canceled"});
    EXPECT_EQ(j["status"], "failed");
    EXPECT_EQ(j["error"]["status"], 504);
    EXPECT_EQ(k.get("/v1/jobs/" + id + "/result").status, 409);
}

// The TTL on the store's own clock, moved by hand (no wall-clock margin): a finished job is kept
// until exactly the TTL has passed since it finished, then it and its result are gone.
TEST(JobStoreTtl, FinishedJobsExpireWhenTheTtlHasPassedOnTheStoresClock) {
    std::atomic<std::int64_t> now_ms{5'000};  // read by the worker thread too
    JobStore store(std::chrono::milliseconds(300), 1u << 20, [&now_ms] {
        return JobStore::Clock::time_point(std::chrono::milliseconds(now_ms.load()));
    });
    auto prepared = testing::test_prepare(std::make_shared<Gate>())(
        api::Kind::kCheck, nlohmann::json{{"test", "doc"}}, api::Limits{});
    ASSERT_TRUE(prepared.has_value());
    std::string id;
    {
        WorkQueue queue(4, 1);
        const auto submitted = store.submit(
            api::Kind::kCheck, std::shared_ptr<const api::Task>(std::move(*prepared)), "\"t\"",
            api::PngOptions{}, "", "", queue, std::chrono::seconds(600));
        ASSERT_EQ(submitted.status, JobStore::SubmitStatus::kCreated);
        id = submitted.job->id;
        queue.join();  // the job has run to its end (at now_ms = 5000)
    }
    ASSERT_TRUE(store.get(id).has_value());
    EXPECT_EQ(store.get(id)->state, JobState::kSucceeded);
    EXPECT_GT(store.result_bytes(), 0u);
    now_ms += 299;
    EXPECT_TRUE(store.get(id).has_value()) << "kept for the whole TTL";
    now_ms += 1;
    EXPECT_FALSE(store.get(id).has_value()) << "gone once the TTL has passed";
    EXPECT_EQ(store.result_bytes(), 0u);
    EXPECT_EQ(store.count_by_state()[static_cast<std::size_t>(JobState::kSucceeded)], 0u);
}

// The queue tells when it runs dry (the drain waits on that instead of polling): after the last
// item ran or was removed, never while another waits or runs.
TEST(WorkQueueIdle, TellsWhenTheLastItemEndsOrIsRemovedAndNotBefore) {
    std::mutex m;
    std::condition_variable cv;
    int told = 0;
    const auto tell = [&] {
        std::lock_guard lock(m);
        ++told;
        cv.notify_all();
    };
    const auto told_now = [&] {
        std::lock_guard lock(m);
        return told;
    };
    const auto far = WorkItem::Clock::now() + std::chrono::seconds(600);
    {
        WorkQueue queue(4, 1, nullptr, core::Simd::kAuto, tell);
        std::promise<void> started, release;
        auto released = release.get_future().share();
        std::atomic<bool> second_ran{false};
        ASSERT_TRUE(queue.try_submit(std::make_shared<WorkItem>(far, [&](WorkItem&) {
            started.set_value();
            released.wait();
        })));
        started.get_future().wait();  // the one worker holds the first item
        ASSERT_TRUE(queue.try_submit(
            std::make_shared<WorkItem>(far, [&](WorkItem&) { second_ran = true; })));
        const auto third = std::make_shared<WorkItem>(far, [](WorkItem&) {});
        ASSERT_TRUE(queue.try_submit(third));
        EXPECT_TRUE(queue.remove(third));  // the second still waits, the first runs
        EXPECT_EQ(told_now(), 0);
        release.set_value();
        std::unique_lock lock(m);
        ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(30), [&] { return told > 0; }));
        EXPECT_TRUE(second_ran.load()) << "told before the second item ran";
        EXPECT_TRUE(queue.idle());
    }
    EXPECT_EQ(told_now(), 1);
    // Without a worker the item only waits: removing it leaves the queue idle, told at once.
    WorkQueue dry(4, 0, nullptr, core::Simd::kAuto, tell);
    const auto waiting = std::make_shared<WorkItem>(far, [](WorkItem&) {});
    ASSERT_TRUE(dry.try_submit(waiting));
    EXPECT_FALSE(dry.idle());
    EXPECT_TRUE(dry.remove(waiting));
    EXPECT_EQ(told_now(), 2);
    EXPECT_TRUE(dry.idle());
}

TEST_F(JobsTest, MemoryCapEvictsTheOldestFinishedFirst) {
    ServerConfig c = gated_config(gate_);
    c.workers = 1;  // jobs finish in submission order
    // Each 64x64 gradient PNG is a few KiB; the cap holds about two of them.
    const std::string request = R"({"test":"image","width":64,"height":64})";
    {
        RunningServer probe(gated_config(gate_));
        Client p(probe.port());
        const std::size_t one = p.post("/v1/fill?png_compression=0", request).body.size();
        c.job_memory = 2 * (one + 1024) + 100;
    }
    RunningServer capped(std::move(c));
    Client k(capped.port());
    std::vector<std::string> ids;
    for (int i = 0; i < 4; ++i) {
        const std::string body =
            R"({"kind":"fill","request":{"test":"image","width":64,"height":)" +
            std::to_string(64 - i) + "}}";
        ids.push_back(k.post("/v1/jobs?png_compression=0", body).json()["id"]);
        ASSERT_EQ(testing::wait_for_job(k, ids.back(), {"succeeded"})["status"], "succeeded");
    }
    EXPECT_EQ(k.get("/v1/jobs/" + ids[0]).status, 404);
    EXPECT_EQ(k.get("/v1/jobs/" + ids[1]).status, 404);
    EXPECT_EQ(k.get("/v1/jobs/" + ids[2]).status, 200);
    EXPECT_EQ(k.get("/v1/jobs/" + ids[3] + "/result").status, 200);
}

TEST_F(JobsTest, IdempotencyKeyReturnsTheSameJobForTheSameBody) {
    const testing::Headers key = {{"Idempotency-Key", "lab-3-student-17"}};
    const Reply first = client_.post("/v1/jobs", job_body("check", R"({"test":"doc"})"), key);
    ASSERT_EQ(first.status, 202);
    // Same request, other spelling: the same job.
    const Reply again =
        client_.post("/v1/jobs", R"({ "request": {"test": "doc"}, "kind": "check" })", key);
    EXPECT_EQ(again.status, 202);
    EXPECT_EQ(again.json()["id"], first.json()["id"]);
    EXPECT_EQ(again.header("location"), first.header("location"));
    // Same key, other body: 422.
    const Reply other = client_.post("/v1/jobs", job_body("check", R"({"test":"gate"})"), key);
    EXPECT_EQ(other.status, 422);
    EXPECT_EQ(other.header("content-type"), "application/problem+json");
    // Another key: another job.
    const Reply fresh = client_.post("/v1/jobs", job_body("check", R"({"test":"doc"})"),
                                     {{"Idempotency-Key", "other"}});
    EXPECT_NE(fresh.json()["id"], first.json()["id"]);
    // A bad key is refused.
    EXPECT_EQ(client_.post("/v1/jobs", job_body("check", R"({"test":"doc"})"),
                           {{"Idempotency-Key", std::string(300, 'k')}})
                  .status,
              400);
}

TEST_F(JobsTest, JobIdsAreUnguessable) {
    const std::string a = submit("check", R"({"test":"doc"})");
    const std::string b = submit("check", R"({"test":"doc"})");
    EXPECT_EQ(a.size(), 32u);
    EXPECT_NE(a, b);
    EXPECT_TRUE(std::all_of(a.begin(), a.end(), [](char c) { return std::isxdigit(c); }));
}

TEST_F(JobsTest, DuringTheDrainStatusAndResultsStayFetchableOnOpenAndNewConnections) {
    // One finished job and one still running when the drain begins.
    const std::string done = submit("fill", R"({"test":"image","width":3,"height":2})");
    ASSERT_EQ(testing::wait_for_job(client_, done, {"succeeded", "failed"})["status"], "succeeded");
    const std::string running = submit("fill", R"({"test":"gate"})");
    ASSERT_TRUE(gate_->wait_for_waiters(1));
    server_.server().begin_drain();
    // The open connection: its answer says it closes.
    const Reply status = client_.get("/v1/jobs/" + done);
    EXPECT_EQ(status.status, 200);
    EXPECT_EQ(status.header("connection"), "close");
    // New connections: the finished job's result, the running job's status, and new work is 503.
    Client fresh(server_.port());
    const Reply result = fresh.get("/v1/jobs/" + done + "/result");
    EXPECT_EQ(result.status, 200);
    EXPECT_EQ(result.header("content-type"), "image/png");
    Client fresh2(server_.port());
    EXPECT_EQ(fresh2.get("/v1/jobs/" + running).json()["status"], "running");
    Client fresh3(server_.port());
    const Reply refused = fresh3.post("/v1/jobs", job_body("fill", R"({"test":"doc"})"));
    EXPECT_EQ(refused.status, 503);
    EXPECT_EQ(refused.header("retry-after"), "5");
    // The running job finishes during the drain and its result is served.
    gate_->open();
    // Every answer closes its connection now: one connection per poll.
    // Bounded by count, not by time: each poll is a new connection and a few hundred microseconds.
    nlohmann::json last = nlohmann::json::object();
    for (int i = 0; i < 20000 && last.value("status", "running") == "running"; ++i) {
        Client poll(server_.port());
        last = poll.get("/v1/jobs/" + running).json();
    }
    EXPECT_EQ(last["status"], "succeeded");
    // Its result fetched too, nothing is left to linger for.
    EXPECT_EQ(Client(server_.port()).get("/v1/jobs/" + running + "/result").status, 200);
    EXPECT_TRUE(server_.server().wait_drained());
}

// The drain lingers for finished jobs whose outcome no client fetched yet, and its wait is woken
// by the fetch of the last one (and by a DELETE): with a linger of 60 s and a drain timeout of
// 120 s it ends within a fraction of that once both are claimed. Status reads of a succeeded job
// do not count (they do not carry the result). (The wait may begin after the fetch; the outcome
// is the same, only the wake-up is not exercised then.)
TEST(JobsDrain, TheLingerEndsWhenTheLastUnfetchedResultIsFetched) {
    auto gate = std::make_shared<Gate>();
    ServerConfig c = gated_config(gate);
    c.drain_timeout = std::chrono::seconds(120);
    c.drain_linger = std::chrono::seconds(60);
    RunningServer server(std::move(c));
    Client client(server.port());
    auto submit = [&](const std::string& request) {
        const Reply r = client.post("/v1/jobs", job_body("fill", request));
        EXPECT_EQ(r.status, 202) << r.body;
        return r.json().value("id", "");
    };
    const std::string fetched_before = submit(R"({"test":"image","width":2,"height":2})");
    const std::string kept = submit(R"({"test":"image","width":3,"height":2})");
    const std::string deleted = submit(R"({"test":"doc"})");
    for (const auto& id : {fetched_before, kept, deleted})
        ASSERT_EQ(testing::wait_for_job(client, id, {"succeeded", "failed"})["status"],
                  "succeeded");
    // Fetched before the drain: not waited for.
    ASSERT_EQ(client.get("/v1/jobs/" + fetched_before + "/result").status, 200);
    EXPECT_EQ(server.server().state().jobs->unfetched(), 2u);
    server.server().begin_drain();
    auto waited = timed_drain_async(server.server());
    EXPECT_EQ(Client(server.port()).get("/v1/jobs/" + kept).status, 200);  // a status read
    EXPECT_EQ(Client(server.port()).request(http::verb::delete_, "/v1/jobs/" + deleted).status, 204);
    EXPECT_EQ(server.server().state().jobs->unfetched(), 1u);
    EXPECT_NE(waited.wait_for(std::chrono::seconds(0)), std::future_status::ready);
    const Reply result = Client(server.port()).get("/v1/jobs/" + kept + "/result");
    EXPECT_EQ(result.status, 200);
    EXPECT_EQ(result.header("content-type"), "image/png");
    const auto [drained, took] = waited.get();
    EXPECT_TRUE(drained);
    EXPECT_EQ(server.server().state().jobs->unfetched(), 0u);
    EXPECT_LT(took, std::chrono::seconds(30));
}

// A gated server whose drain lingers `linger` (drain timeout 120 s) has one finished job nobody
// fetched when its drain begins: how the drain's wait ended, and what was left unfetched.
struct UnfetchedDrain {
    testing::DrainWait wait;
    std::size_t unfetched = 0;
};
UnfetchedDrain drain_with_one_unfetched_job(std::chrono::milliseconds linger) {
    ServerConfig c = gated_config(std::make_shared<Gate>());
    c.drain_timeout = std::chrono::seconds(120);
    c.drain_linger = linger;
    RunningServer server(std::move(c));
    Client client(server.port());
    const Reply r = client.post("/v1/jobs", job_body("fill", R"({"test":"doc"})"));
    EXPECT_EQ(r.status, 202) << r.body;
    EXPECT_EQ(testing::wait_for_job(client, r.json().value("id", ""),
                                    {"succeeded", "failed"})["status"],
              "succeeded");
    server.server().begin_drain();
    const testing::DrainWait wait = timed_drain(server.server());
    return {wait, server.server().state().jobs->unfetched()};
}

// Nobody fetches: the drain's wait ends after the linger (from the end of the work), not at the
// drain timeout, and says the work finished.
TEST(JobsDrain, AnUnfetchedResultHoldsTheDrainForTheLingerOnly) {
    const UnfetchedDrain d = drain_with_one_unfetched_job(std::chrono::milliseconds(300));
    EXPECT_TRUE(d.wait.drained);
    EXPECT_GE(d.wait.took, std::chrono::milliseconds(300));
    EXPECT_LT(d.wait.took, std::chrono::seconds(60));
    EXPECT_EQ(d.unfetched, 1u);  // lost with the process
}

// A linger of 0: the wait ends with the work, as without one.
TEST(JobsDrain, ALingerOfZeroDoesNotWait) {
    const UnfetchedDrain d = drain_with_one_unfetched_job(std::chrono::milliseconds(0));
    EXPECT_TRUE(d.wait.drained);
    EXPECT_LT(d.wait.took, std::chrono::seconds(60));
    EXPECT_EQ(d.unfetched, 1u);
}

}  // namespace
}  // namespace shadelab::server
