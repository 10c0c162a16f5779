// The HTTP contract of the v1 API against the real server on an ephemeral loopback port: routes,
// statuses, headers, content negotiation, errors, limits, timeouts, overload.
#include "server/server.h"

#include <future>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "api/png_codec.h"
#include "tests/server/test_client.h"

namespace shadelab::server {
namespace {

using testing::Client;
using testing::Gate;
using testing::GatedServerTest;
using testing::Reply;
using testing::RunningServer;
using testing::gated_config;
using testing::timed_drain_async;

void expect_problem(const Reply& r, int status) {
    EXPECT_EQ(r.status, status) << r.body;
    EXPECT_EQ(r.header("content-type"), "application/problem+json") << r.body;
    const auto j = r.json();
    EXPECT_EQ(j["status"], status);
    EXPECT_TRUE(j.contains("type") && j.contains("title") && j.contains("detail") &&
                j["errors"].is_array())
        << r.body;
}

using ServerTest = GatedServerTest;

TEST_F(ServerTest, HealthzAnswersOkWithTheVersionHeader) {
    const Reply r = client_.get("/healthz");
    EXPECT_EQ(r.status, 200);
    EXPECT_EQ(r.json(), (nlohmann::json{{"status", "ok"}}));
    EXPECT_EQ(r.header("x-shadelab-version"), api::renderer_version());
}

TEST_F(ServerTest, VersionRouteMatchesTheHeader) {
    const Reply r = client_.get("/version");
    ASSERT_EQ(r.status, 200);
    EXPECT_EQ(r.json()["version"], std::string(api::renderer_version()));
    EXPECT_EQ(r.json()["renderer_version"], std::string(api::renderer_version()));
}

TEST_F(ServerTest, ReadyzIsReadyWhenIdle) {
    const Reply r = client_.get("/readyz");
    EXPECT_EQ(r.status, 200);
    EXPECT_EQ(r.json()["status"], "ready");
}

TEST_F(ServerTest, IndexPageLinksToTheDocument) {
    const Reply r = client_.get("/");
    EXPECT_EQ(r.status, 200);
    EXPECT_NE(r.header("content-type").find("text/html"), std::string::npos);
    // The playground links the document relative to its <base href="/">, or absolutely.
    EXPECT_TRUE(r.body.find("href=\"/openapi.json\"") != std::string::npos ||
                (r.body.find("<base href=\"/\">") != std::string::npos &&
                 r.body.find("href=\"openapi.json\"") != std::string::npos))
        << r.body.substr(0, 400);
}

TEST_F(ServerTest, EveryResponseCarriesTheVersionHeaderErrorsToo) {
    for (const Reply& r : {client_.get("/nope"), client_.post("/healthz", "{}"),
                           client_.post("/v1/fill", "{", {})}) {
        EXPECT_EQ(r.header("x-shadelab-version"), api::renderer_version()) << r.status;
    }
}

TEST_F(ServerTest, UnknownRouteIs404Problem) {
    expect_problem(client_.get("/v2/render"), 404);
    expect_problem(client_.get("/healthz/"), 404);
    expect_problem(client_.get("//healthz"), 404);
    expect_problem(client_.get("/v1/jobs/abc/result/extra"), 404);
}

TEST_F(ServerTest, WrongMethodIs405WithAllow) {
    Reply r = client_.post("/healthz", "{}");
    expect_problem(r, 405);
    EXPECT_EQ(r.header("allow"), "GET, HEAD");
    r = client_.get("/v1/render");
    expect_problem(r, 405);
    EXPECT_EQ(r.header("allow"), "POST");
    r = client_.request(http::verb::put, "/v1/jobs/123");
    expect_problem(r, 405);
    EXPECT_EQ(r.header("allow"), "GET, HEAD, DELETE");
}

TEST_F(ServerTest, PathTraversalFindsNothing) {
    for (const char* path : {"/../../etc/passwd", "/v1/../healthz", "/%2e%2e/%2e%2e/etc/passwd",
                             "/openapi.json/../../etc/passwd", "/v1/jobs/../../etc/passwd"}) {
        const Reply r = client_.get(path);
        EXPECT_TRUE(r.status == 404 || r.status == 400) << path << " " << r.status;
        EXPECT_EQ(r.header("content-type"), "application/problem+json");
    }
    EXPECT_EQ(client_.get("/healthz").status, 200);
}

TEST_F(ServerTest, ImageRouteAnswersPngWithStrongEtag) {
    const std::string body = R"({"test":"image","width":5,"height":3})";
    const Reply r = client_.post("/v1/fill", body);
    ASSERT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(r.header("content-type"), "image/png");
    const std::span<const std::uint8_t> bytes(
        reinterpret_cast<const std::uint8_t*>(r.body.data()), r.body.size());
    const auto image = api::decode_png(bytes, api::Limits{}, "");
    ASSERT_TRUE(image.has_value());
    EXPECT_EQ(image->width, 5);
    EXPECT_EQ(image->height, 3);
    EXPECT_EQ(image->at(4, 2)[0], 28);  // x * 7, the task's gradient
    // Strong (no W/), quoted, and a function of the parsed request: other key order and white
    // space give the same tag; another request another one.
    const std::string tag = r.header("etag");
    EXPECT_EQ(tag, api::etag_for(api::Kind::kFill, nlohmann::json::parse(body)));
    EXPECT_EQ(tag.front(), '"');
    const Reply reordered = client_.post("/v1/fill", R"({ "height" : 3, "width": 5, "test":"image" })");
    EXPECT_EQ(reordered.header("etag"), tag);
    EXPECT_EQ(reordered.body, r.body);
    EXPECT_NE(client_.post("/v1/fill", R"({"test":"image","width":5,"height":4})").header("etag"),
              tag);
}

TEST_F(ServerTest, AcceptJsonGivesTheEnvelope) {
    const std::string body = R"({"test":"image","width":6,"height":2})";
    const Reply png = client_.post("/v1/render", body);
    const Reply env = client_.post("/v1/render", body, {{"Accept", "application/json"}});
    ASSERT_EQ(env.status, 200) << env.body;
    EXPECT_EQ(env.header("content-type"), "application/json");
    const auto j = env.json();
    EXPECT_EQ(j["width"], 6);
    EXPECT_EQ(j["height"], 2);
    EXPECT_EQ(j["stats"]["pixels_filled"], 12);
    EXPECT_TRUE(j["stats"].contains("time_ms"));
    const auto decoded = api::base64_decode(j["png_base64"].get<std::string>());
    ASSERT_TRUE(decoded.has_value());
    EXPECT_EQ(std::string(decoded->begin(), decoded->end()), png.body);
    EXPECT_NE(env.header("etag"), png.header("etag"));  // another representation
    // Weak: stats.time_ms makes the bytes differ between runs (RFC 9110 8.8.1).
    EXPECT_EQ(env.header("etag"), "W/" + png.header("etag").substr(0, png.header("etag").size() - 1) +
                                      "-json\"");
    EXPECT_EQ(env.header("vary"), "Accept");
}

TEST_F(ServerTest, AcceptNegotiationPrefersPngOnTies) {
    const std::string body = R"({"test":"image"})";
    EXPECT_EQ(client_.post("/v1/fill", body, {{"Accept", "*/*"}}).header("content-type"),
              "image/png");
    EXPECT_EQ(client_.post("/v1/fill", body, {{"Accept", "image/png, application/json"}})
                  .header("content-type"),
              "image/png");
    EXPECT_EQ(client_.post("/v1/fill", body, {{"Accept", "image/png;q=0.5, application/json"}})
                  .header("content-type"),
              "application/json");
    expect_problem(client_.post("/v1/fill", body, {{"Accept", "text/html"}}), 406);
}

TEST_F(ServerTest, PngCompressionQueryChangesSizeNotPixels) {
    const std::string body = R"({"test":"image","width":64,"height":64})";
    const Reply fast = client_.post("/v1/fill", body);
    const Reply none = client_.post("/v1/fill?png_compression=0", body);
    const Reply best = client_.post("/v1/fill?png_compression=9", body);
    ASSERT_EQ(none.status, 200);
    ASSERT_EQ(best.status, 200);
    EXPECT_GT(none.body.size(), best.body.size());
    auto pixels = [](const Reply& r) {
        const std::span<const std::uint8_t> b(reinterpret_cast<const std::uint8_t*>(r.body.data()),
                                              r.body.size());
        return api::decode_png(b, api::Limits{}, "")->rgb;
    };
    EXPECT_EQ(pixels(none), pixels(fast));
    EXPECT_EQ(pixels(best), pixels(fast));
    EXPECT_NE(none.header("etag"), fast.header("etag"));
    for (const char* bad : {"?png_compression=10", "?png_compression=-1", "?png_compression=x",
                            "?png_compression=", "?colour=red"}) {
        const Reply r = client_.post(std::string("/v1/fill") + bad, body);
        expect_problem(r, 422);
    }
    expect_problem(client_.post("/v1/fill?png_compression=%zz", body), 400);
}

TEST_F(ServerTest, JsonRoutesAnswerJson) {
    const Reply r = client_.post("/v1/transform", R"({"test":"doc"})");
    ASSERT_EQ(r.status, 200);
    EXPECT_EQ(r.header("content-type"), "application/json");
    EXPECT_EQ(r.json()["answer"], 42);
    EXPECT_FALSE(r.has("etag"));
}

TEST_F(ServerTest, ContentTypeMustBeJson) {
    const std::string body = R"({"test":"doc"})";
    expect_problem(client_.post("/v1/check", body, {{"Content-Type", "text/plain"}}), 415);
    expect_problem(client_.post("/v1/check", body, {{"Content-Type", "application/json-seq"}}),
                   415);
    expect_problem(
        client_.post("/v1/check", body, {{"Content-Type", "application/json; charset=latin1"}}),
        415);
    EXPECT_EQ(
        client_.post("/v1/check", body, {{"Content-Type", "Application/JSON; charset=UTF-8"}})
            .status,
        200);
    // A POST without Content-Type at all.
    const std::string raw = "POST /v1/check HTTP/1.1\r\nHost: x\r\nContent-Length: " +
                            std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
    const std::string answer = testing::raw_exchange(server_.port(), raw,
                                                     std::chrono::milliseconds(2000));
    EXPECT_EQ(testing::raw_status(answer), 415);
}

TEST_F(ServerTest, MalformedJsonIs400WithAPointerOrOffset) {
    expect_problem(client_.post("/v1/fill", "{"), 400);
    expect_problem(client_.post("/v1/fill", R"({"width": 1, "width": 2})"), 400);
    expect_problem(client_.post("/v1/fill", std::string(100, '[') + std::string(100, ']')), 400);
    expect_problem(client_.post("/v1/fill", R"({"width": NaN})"), 400);
    expect_problem(client_.post("/v1/fill", R"({"width": 1e999})"), 400);
    expect_problem(client_.post("/v1/fill", "{\"a\": \"\xff\xfe\"}"), 400);
    expect_problem(client_.post("/v1/fill", "{} {}"), 400);
}

TEST_F(ServerTest, InvalidFieldsAre422WithPointers) {
    const Reply r = client_.post("/v1/fill", R"({"test":"image","width":"wide","heigth":3})");
    expect_problem(r, 422);
    const auto errors = r.json()["errors"];
    std::set<std::string> pointers;
    for (const auto& e : errors) pointers.insert(e["pointer"]);
    EXPECT_TRUE(pointers.contains("/width")) << r.body;
    EXPECT_TRUE(pointers.contains("/heigth")) << r.body;  // unknown field named
}

TEST_F(ServerTest, OversizedBodyIs413BeforeItIsRead) {
    ServerConfig c = gated_config(gate_);
    c.body_limit = 1024;
    RunningServer small(std::move(c));
    // Content-Length over the limit: the answer comes without the body ever being sent.
    bool closed = false;
    const std::string raw = testing::raw_exchange(
        small.port(),
        "POST /v1/fill HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
        "Content-Length: 1000000000\r\n\r\n",
        std::chrono::milliseconds(3000), &closed);
    EXPECT_EQ(testing::raw_status(raw), 413) << raw;
    EXPECT_NE(raw.find("application/problem+json"), std::string::npos);
    EXPECT_TRUE(closed);
    // Chunked over the limit.
    const std::string chunked = testing::raw_exchange(
        small.port(),
        "POST /v1/fill HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
        "Transfer-Encoding: chunked\r\n\r\n800\r\n" + std::string(0x800, ' ') + "\r\n0\r\n\r\n",
        std::chrono::milliseconds(3000));
    EXPECT_EQ(testing::raw_status(chunked), 413) << chunked;
    Client after(small.port());
    EXPECT_EQ(after.get("/healthz").status, 200);
}

TEST_F(ServerTest, OversizedHeadersAre431) {
    const std::string raw = testing::raw_exchange(
        server_.port(),
        "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(20 * 1024, 'a') + "\r\n\r\n",
        std::chrono::milliseconds(3000));
    EXPECT_EQ(testing::raw_status(raw), 431) << raw.substr(0, 200);
    EXPECT_EQ(client_.get("/healthz").status, 200);
}

// Over a real socket, event-driven: a header that never ends is answered 408 and closed, not
// before the header timeout (300 ms in the test config) and long before the client gives up.
// How reads within the header do not move its deadline (a trickle): SessionTimer's tests.
TEST_F(ServerTest, HeaderThatNeverEndsIs408AfterTheHeaderTimeout) {
    const auto start = std::chrono::steady_clock::now();  // before the first byte is sent
    bool closed = false;
    const std::string raw = testing::raw_exchange(
        server_.port(), "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: aaaa",
        std::chrono::milliseconds(10'000), &closed);
    const auto elapsed = std::chrono::steady_clock::now() - start;
    EXPECT_EQ(testing::raw_status(raw), 408) << raw;
    EXPECT_TRUE(closed);
    EXPECT_GE(elapsed, std::chrono::milliseconds(300));
    EXPECT_LT(elapsed, std::chrono::milliseconds(10'000));
    EXPECT_EQ(client_.get("/healthz").status, 200);
}

TEST_F(ServerTest, BodyThatNeverCompletesIs408WithinTheBodyTimeout) {
    const auto start = std::chrono::steady_clock::now();
    bool closed = false;
    const std::string raw = testing::raw_exchange(
        server_.port(),
        "POST /v1/transform HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
        "Content-Length: 100\r\n\r\n{\"point\"",
        std::chrono::milliseconds(10'000), &closed);
    const auto elapsed = std::chrono::steady_clock::now() - start;
    EXPECT_EQ(testing::raw_status(raw), 408) << raw;
    EXPECT_TRUE(closed);
    // Body timeout 300 ms in the test config, counted from the end of the header (later); the
    // upper bound is the client's own wait (a closed connection is seen before it ends).
    EXPECT_GE(elapsed, std::chrono::milliseconds(300));
    EXPECT_LT(elapsed, std::chrono::milliseconds(10'000));
}

TEST_F(ServerTest, SilentConnectionIsClosedAfterIdleTimeout) {
    ServerConfig c = gated_config(gate_);
    c.idle_timeout = std::chrono::milliseconds(200);
    RunningServer quick(std::move(c));
    Client idle(quick.port());
    EXPECT_EQ(idle.get("/healthz").status, 200);
    EXPECT_TRUE(idle.closed_by_server(std::chrono::seconds(10)));
}

// The session's one timer is moved only when a phase needs an earlier deadline: after a request
// (header phase, 100 ms) the timer still wakes at the old header deadline, and must then wait on
// for the idle timeout instead of closing the connection early (SessionTimer's tests drive this
// with explicit times). Over a real socket, event-driven: the close is awaited, and it cannot
// come sooner than the idle timeout after the request was sent (the server counts from the end
// of its answer, later); a close at the old header deadline would come about 100 ms after.
TEST_F(ServerTest, IdleTimeoutCountsFromTheLastAnswerNotFromAnEarlierPhase) {
    ServerConfig c = gated_config(gate_);
    c.header_timeout = std::chrono::milliseconds(100);
    c.idle_timeout = std::chrono::milliseconds(1200);
    RunningServer quick(std::move(c));
    Client idle(quick.port());
    EXPECT_EQ(idle.get("/healthz").status, 200);
    const auto sent = std::chrono::steady_clock::now();  // before the second request
    EXPECT_EQ(idle.get("/healthz").status, 200);
    EXPECT_TRUE(idle.closed_by_server(std::chrono::seconds(10)));
    EXPECT_GE(std::chrono::steady_clock::now() - sent, std::chrono::milliseconds(1200));
}

TEST_F(ServerTest, KeepAliveServesManyRequestsOnOneConnection) {
    for (int i = 0; i < 50; ++i) ASSERT_EQ(client_.get("/healthz").status, 200);
}

TEST_F(ServerTest, PipelinedRequestsAreAnsweredInOrder) {
    const std::string one = "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";
    const std::string last = "GET /nope HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
    const std::string raw = testing::raw_exchange(server_.port(), one + one + one + last,
                                                  std::chrono::milliseconds(3000));
    std::size_t count = 0, pos = 0;
    while ((pos = raw.find("HTTP/1.1 200", pos)) != std::string::npos) ++count, ++pos;
    EXPECT_EQ(count, 3u);
    EXPECT_NE(raw.find("HTTP/1.1 404"), std::string::npos);
    EXPECT_LT(raw.rfind("HTTP/1.1 200"), raw.find("HTTP/1.1 404"));
}

TEST_F(ServerTest, DuplicateContentLengthIs400AndCloses) {
    for (const std::string& headers :
         {std::string("Content-Length: 2\r\nContent-Length: 2\r\n"),
          std::string("Content-Length: 2\r\nContent-Length: 3\r\n"),
          std::string("Content-Length: 2, 2\r\n"),
          std::string("Content-Length: 2\r\nTransfer-Encoding: chunked\r\n"),
          std::string("Transfer-Encoding: chunked\r\nContent-Length: 2\r\n"),
          std::string("Transfer-Encoding: gzip\r\nContent-Length: 2\r\n"),
          std::string("Transfer-Encoding: chunked, gzip\r\n")}) {
        bool closed = false;
        const std::string raw = testing::raw_exchange(
            server_.port(),
            "POST /v1/transform HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n" +
                headers + "\r\n{}GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n",
            std::chrono::milliseconds(3000), &closed);
        EXPECT_EQ(testing::raw_status(raw), 400) << headers << raw;
        EXPECT_TRUE(closed) << headers;
        // The smuggled second request is never answered.
        EXPECT_EQ(raw.find("HTTP/1.1 200"), std::string::npos) << headers;
    }
    EXPECT_EQ(client_.get("/healthz").status, 200);
}

TEST_F(ServerTest, GarbageRequestLineIs400) {
    for (const std::string& junk : {std::string("HELLO\r\n\r\n"), std::string("GET\r\n\r\n"),
                                    std::string("GET / HTTP/9.9\r\n\r\n"),
                                    std::string("\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03", 11)}) {
        const std::string raw =
            testing::raw_exchange(server_.port(), junk, std::chrono::milliseconds(2000));
        const int status = testing::raw_status(raw);
        EXPECT_TRUE(status == 400 || status == 505 || status == 408) << junk << raw;
    }
    EXPECT_EQ(client_.get("/healthz").status, 200);
}

TEST_F(ServerTest, AbsoluteFormTargetIs400) {
    const std::string raw = testing::raw_exchange(
        server_.port(), "GET http://evil/healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n",
        std::chrono::milliseconds(2000));
    EXPECT_EQ(testing::raw_status(raw), 400) << raw;
}

TEST_F(ServerTest, Expect100ContinueGetsContinueThenTheAnswer) {
    const std::string body = R"({"test":"doc"})";
    const std::string raw = testing::raw_exchange(
        server_.port(),
        "POST /v1/transform HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
        "Expect: 100-continue\r\nConnection: close\r\nContent-Length: " +
            std::to_string(body.size()) + "\r\n\r\n" + body,
        std::chrono::milliseconds(3000));
    EXPECT_EQ(testing::raw_status(raw), 100) << raw;
    EXPECT_NE(raw.find("HTTP/1.1 200"), std::string::npos) << raw;
}

TEST_F(ServerTest, FullQueueIs503WithRetryAfterAndReadyzSaysSo) {
    ServerConfig c = gated_config(gate_);
    c.workers = 1;
    c.queue_depth = 1;
    RunningServer busy(std::move(c));
    // One running (held on the gate), one waiting: the queue is full.
    std::thread running([&] {
        Client k(busy.port());
        EXPECT_EQ(k.post("/v1/transform", R"({"test":"gate"})").status, 200);
    });
    ASSERT_TRUE(gate_->wait_for_waiters(1));
    std::thread waiting([&] {
        Client k(busy.port());
        EXPECT_EQ(k.post("/v1/transform", R"({"test":"gate"})").status, 200);
    });
    Client probe(busy.port());
    // The waiter is queued once the queue reports full.
    ASSERT_TRUE(testing::eventually([&] { return probe.get("/readyz").status != 200; }));
    const Reply ready = probe.get("/readyz");
    expect_problem(ready, 503);
    EXPECT_FALSE(ready.header("retry-after").empty());
    const auto start = std::chrono::steady_clock::now();
    const Reply refused = probe.post("/v1/transform", R"({"test":"doc"})");
    expect_problem(refused, 503);
    EXPECT_EQ(refused.header("retry-after"), "1");
    // At once: a refusal that waited for a slot would wait for the gate, which opens only below.
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
    // Jobs share the queue.
    expect_problem(probe.post("/v1/jobs", R"({"kind":"transform","request":{"test":"doc"}})"),
                   503);
    // Cheap routes still answer.
    EXPECT_EQ(probe.get("/healthz").status, 200);
    gate_->open();
    running.join();
    waiting.join();
    EXPECT_EQ(probe.get("/readyz").status, 200);
    EXPECT_EQ(probe.post("/v1/transform", R"({"test":"doc"})").status, 200);
}

TEST_F(ServerTest, SyncRequestPastTheDeadlineIs504AndTheWorkerIsFreed) {
    ServerConfig c = gated_config(gate_);
    c.workers = 1;
    c.job_deadline = std::chrono::milliseconds(200);
    RunningServer strict(std::move(c));
    Client k(strict.port());
    const auto start = std::chrono::steady_clock::now();
    const Reply r = k.post("/v1/render", R"({"test":"gate"})");
    expect_problem(r, 504);
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(3));
    // The one worker is free again: the next request runs.
    EXPECT_EQ(k.post("/v1/transform", R"({"test":"doc"})").status, 200);
}

TEST_F(ServerTest, MetricsArePrometheusText) {
    client_.get("/healthz");
    client_.get("/nope");
    client_.post("/v1/fill", R"({"test":"image","width":10,"height":10})");
    const Reply r = client_.get("/metrics");
    ASSERT_EQ(r.status, 200);
    EXPECT_NE(r.header("content-type").find("text/plain"), std::string::npos);
    const std::string& m = r.body;
    EXPECT_NE(m.find("shadelab_http_requests_total{route=\"/healthz\",method=\"GET\",status=\"200\"} 1"),
              std::string::npos) << m;
    EXPECT_NE(m.find("route=\"unmatched\",method=\"GET\",status=\"404\"} 1"), std::string::npos);
    EXPECT_NE(m.find("# TYPE shadelab_http_request_duration_seconds histogram"),
              std::string::npos);
    EXPECT_NE(m.find("shadelab_http_request_duration_seconds_bucket{route=\"/healthz\",le=\"+Inf\"} 1"),
              std::string::npos);
    EXPECT_NE(m.find("shadelab_queue_depth 0"), std::string::npos);
    EXPECT_NE(m.find("shadelab_jobs{state=\"queued\"} 0"), std::string::npos);
    EXPECT_NE(m.find("shadelab_runs_total{kind=\"fill\"} 1"), std::string::npos);
    EXPECT_NE(m.find("shadelab_pixels_total 100"), std::string::npos);
    EXPECT_NE(m.find("shadelab_renders_total 0"), std::string::npos);
    // Every sample line is `name{labels} value` or `name value`.
    std::istringstream lines(m);
    for (std::string line; std::getline(lines, line);) {
        if (line.empty() || line[0] == '#') continue;
        const auto space = line.rfind(' ');
        ASSERT_NE(space, std::string::npos) << line;
        EXPECT_NO_THROW((void)std::stod(line.substr(space + 1))) << line;
    }
}

TEST_F(ServerTest, DrainRefusesNewWorkAndReportsNotReady) {
    // While draining every answer closes its connection; new connections are still accepted.
    Client again(server_.port());
    ASSERT_EQ(again.get("/healthz").status, 200);
    server_.server().begin_drain();
    expect_problem(client_.get("/readyz"), 503);
    const Reply r = again.post("/v1/transform", R"({"test":"doc"})");
    expect_problem(r, 503);
    EXPECT_FALSE(r.header("retry-after").empty());
    EXPECT_EQ(r.header("connection"), "close");
}

}  // namespace
}  // namespace shadelab::server

namespace shadelab::server {
namespace {

// A gated server whose drain (of `drain_timeout`) begins while one fill request is held on the
// gate; answered() opens the gate and gives the request's status.
class DrainWithHeldRequest {
public:
    explicit DrainWithHeldRequest(std::chrono::milliseconds drain_timeout)
        : server_(config(gate_, drain_timeout)), request_([this] {
              Client k(server_.port());
              status_ = k.post("/v1/fill", R"({"test":"gate"})").status;
          }) {
        held_ = gate_->wait_for_waiters(1);
        server_.server().begin_drain();
    }
    ~DrainWithHeldRequest() { answered(); }
    /// True once the request was seen held on the gate before the drain began.
    [[nodiscard]] bool held() const { return held_; }
    Server& server() { return server_.server(); }
    void release() { gate_->open(); }
    int answered() {
        release();
        if (request_.joinable()) request_.join();
        return status_;
    }

private:
    static ServerConfig config(std::shared_ptr<Gate> gate, std::chrono::milliseconds timeout) {
        ServerConfig c = gated_config(std::move(gate));
        c.drain_timeout = timeout;
        return c;
    }
    std::shared_ptr<Gate> gate_ = std::make_shared<Gate>();
    RunningServer server_;
    int status_ = 0;  // read after join()
    std::thread request_;
    bool held_ = false;
};

TEST(ServerDrain, WorkInFlightCompletesBeforeTheDrainEnds) {
    DrainWithHeldRequest d(std::chrono::milliseconds(200));
    ASSERT_TRUE(d.held());
    // Held on the gate, the work cannot finish: the drain runs to its timeout and says so (no
    // sleep: the outcome does not depend on how long the wait takes).
    EXPECT_FALSE(d.server().wait_drained());
    d.release();
    // Released, it finishes; each wait ends as soon as nothing runs (at most 300 x 200 ms).
    bool drained = false;
    for (int i = 0; i < 300 && !drained; ++i) drained = d.server().wait_drained();
    EXPECT_TRUE(drained);
    EXPECT_EQ(d.answered(), 200);
}

// The drain's wait is woken when the work runs dry and the last answer is out (no polling, no
// wait for its timeout): with a drain timeout of 120 s it ends within a fraction of that once the
// held work is released. (The wait may begin after the release; the outcome is the same, only
// the wake-up is not exercised then.)
TEST(ServerDrain, TheWaitEndsWithTheLastAnswerNotAtTheDrainTimeout) {
    DrainWithHeldRequest d(std::chrono::seconds(120));
    ASSERT_TRUE(d.held());
    auto waited = timed_drain_async(d.server());
    d.release();
    const auto [drained, took] = waited.get();
    EXPECT_TRUE(drained);
    EXPECT_EQ(d.answered(), 200);
    EXPECT_LT(took, std::chrono::seconds(60));
}

}  // namespace
}  // namespace shadelab::server
