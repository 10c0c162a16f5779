// The result cache (in-process tier) and the job routes without their backend: the cache never
// changes a byte of an answer (against a server without it and against the committed golden
// pictures), /v1/compare reuses a cached reference, hits and misses show in the header and in
// /metrics, the LRU stays within its bytes; with --redis pointing at nothing, job routes answer
// 503 problems at once, /readyz is 503, and the synchronous routes still work.
#include <fstream>
#include <iterator>
#include <regex>

#include <gtest/gtest.h>

#include "api/png_codec.h"
#include "tests/server/refused_port.h"
#include "tests/server/test_client.h"

namespace shadelab::server {
namespace {

using testing::Client;
using testing::Reply;
using testing::RunningServer;

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

std::string example(const std::string& name) {
    return read_file(std::string(SHADELAB_SOURCE_DIR) + "/examples/" + name);
}

ServerConfig with_cache(std::uint64_t bytes) {
    ServerConfig c = testing::test_config();
    c.cache_bytes = bytes;
    return c;
}

/// A sample of /metrics ("" when absent).
std::string metric(Client& client, const std::string& series) {
    const std::string text = client.get("/metrics").body;
    const auto at = text.find("\n" + series + " ");
    if (at == std::string::npos) return "";
    const auto start = at + series.size() + 2;
    return text.substr(start, text.find('\n', start) - start);
}

std::string compare_body(const std::string& request, const std::string& candidate_png) {
    const std::span<const std::uint8_t> bytes(
        reinterpret_cast<const std::uint8_t*>(candidate_png.data()), candidate_png.size());
    return R"({"kind":"render","request":)" + request + R"(,"candidate_png_base64":")" +
           api::base64_encode(bytes) + R"("})";
}

class CacheTest : public ::testing::Test {
protected:
    RunningServer cached_{with_cache(64ull << 20)};
    RunningServer plain_{with_cache(0)};
    Client cached_client_{cached_.port()};
    Client plain_client_{plain_.port()};
};

TEST_F(CacheTest, NeverChangesAByteOfAnImage) {
    for (const char* name : {"render/sphere_phong", "render/sphere_flat", "render/mach_bands",
                             "fill/triangle"}) {
        const std::string request = example(std::string(name) + ".json");
        const std::string route = std::string(name).starts_with("fill") ? "/v1/fill" : "/v1/render";
        const Reply plain = plain_client_.post(route, request);
        const Reply miss = cached_client_.post(route, request);
        const Reply hit = cached_client_.post(route, request);
        ASSERT_EQ(plain.status, 200) << name << plain.body;
        ASSERT_EQ(miss.status, 200) << name;
        ASSERT_EQ(hit.status, 200) << name;
        EXPECT_FALSE(plain.has("x-shadelab-cache")) << name;
        EXPECT_EQ(miss.header("x-shadelab-cache"), "miss") << name;
        EXPECT_EQ(hit.header("x-shadelab-cache"), "hit") << name;
        EXPECT_EQ(miss.body, plain.body) << name;
        EXPECT_EQ(hit.body, plain.body) << name;
        EXPECT_EQ(hit.header("etag"), plain.header("etag")) << name;
        EXPECT_EQ(hit.header("content-type"), "image/png") << name;
        // The committed pictures, made by the offline CLI without any cache.
        const std::string golden = example(std::string(name) + ".png");
        if (!golden.empty()) {
            EXPECT_EQ(hit.body, golden) << name;
        }
    }
}

TEST_F(CacheTest, AnotherPngLevelOrKeyOrderIsItsOwnEntryOrTheSame) {
    const std::string request = example("fill/triangle.json");
    ASSERT_EQ(cached_client_.post("/v1/fill", request).header("x-shadelab-cache"), "miss");
    // Another level is other bytes: another entry.
    const Reply z9 = cached_client_.post("/v1/fill?png_compression=9", request);
    EXPECT_EQ(z9.header("x-shadelab-cache"), "miss");
    EXPECT_EQ(z9.body, plain_client_.post("/v1/fill?png_compression=9", request).body);
    // The same request with its keys in another order and other spacing: the same entry.
    const std::string reordered =
        R"({"shapes":[{"outline":[0,0,0],"color":[1,0,0],"contours":[[[4,4],[60,10],[30,44]]]}],)"
        R"("algorithm":"parity","background":[1,1,1],"height":48,"width":64})";
    const Reply same = cached_client_.post("/v1/fill", reordered);
    EXPECT_EQ(same.header("x-shadelab-cache"), "hit");
    EXPECT_EQ(same.body, plain_client_.post("/v1/fill", request).body);
}

TEST_F(CacheTest, JsonEnvelopeCarriesTheSamePng) {
    const std::string request = example("render/sphere_gouraud.json");
    const testing::Headers json_accept = {{"Accept", "application/json"}};
    const Reply plain = plain_client_.post("/v1/render", request, json_accept);
    cached_client_.post("/v1/render", request);
    const Reply hit = cached_client_.post("/v1/render", request, json_accept);
    ASSERT_EQ(hit.status, 200);
    EXPECT_EQ(hit.header("x-shadelab-cache"), "hit");
    EXPECT_EQ(hit.json()["png_base64"], plain.json()["png_base64"]);
    EXPECT_EQ(hit.header("etag"), plain.header("etag"));
    auto a = hit.json()["stats"], b = plain.json()["stats"];
    a.erase("time_ms");
    b.erase("time_ms");
    EXPECT_EQ(a, b);  // only the time spent differs, as between any two runs
}

TEST_F(CacheTest, CompareReusesTheCachedReferenceAndAnswersTheSameBytes) {
    const std::string request = example("render/sphere_phong.json");
    const std::string reference = plain_client_.post("/v1/render", request).body;
    // A candidate that is not the reference: the Gouraud picture of the same scene.
    const std::string gouraud = example("render/sphere_gouraud.png");
    for (const std::string* candidate : {&reference, &gouraud}) {
        const std::string body = compare_body(request, *candidate);
        const Reply plain = plain_client_.post("/v1/compare", body);
        ASSERT_EQ(plain.status, 200) << plain.body;
        const Reply first = cached_client_.post("/v1/compare", body);
        const Reply second = cached_client_.post("/v1/compare", body);
        EXPECT_EQ(first.body, plain.body);
        EXPECT_EQ(second.body, plain.body);
        EXPECT_EQ(second.header("x-shadelab-cache"), "hit");
    }
    EXPECT_EQ(plain_client_.post("/v1/compare", compare_body(request, reference)).json()["pass"],
              true);
    EXPECT_EQ(plain_client_.post("/v1/compare", compare_body(request, gouraud)).json()["pass"],
              false);

    // A fresh server: render once, then a compare of the same request finds its reference.
    RunningServer fresh(with_cache(64ull << 20));
    Client c(fresh.port());
    ASSERT_EQ(c.post("/v1/render", request).header("x-shadelab-cache"), "miss");
    const std::string renders = metric(c, R"(shadelab_runs_total{kind="render"})");
    const Reply compared = c.post("/v1/compare", compare_body(request, gouraud));
    EXPECT_EQ(compared.header("x-shadelab-cache"), "hit");
    EXPECT_EQ(compared.body, plain_client_.post("/v1/compare", compare_body(request, gouraud)).body);
    EXPECT_EQ(metric(c, R"(shadelab_runs_total{kind="render"})"), renders);
    // And the other way: a compare renders the reference, a render then hits it.
    RunningServer other(with_cache(64ull << 20));
    Client d(other.port());
    EXPECT_EQ(d.post("/v1/compare", compare_body(request, gouraud)).header("x-shadelab-cache"),
              "miss");
    const Reply rendered = d.post("/v1/render", request);
    EXPECT_EQ(rendered.header("x-shadelab-cache"), "hit");
    EXPECT_EQ(rendered.body, reference);
}

TEST_F(CacheTest, ALargeBodyIsKeyedOnTheWorkerAndStillHits) {
    // A compare body over 64 KiB (the candidate's base64 broken into lines, which base64
    // allows): its ETag and cache keys are hashed on the worker, not on the I/O thread. The
    // answer is the bytes of the same compare without the line breaks (from a server without
    // cache), the second post is a hit, and so is the reference for a render of the request.
    const std::string request = example("render/sphere_phong.json");
    const std::string gouraud = example("render/sphere_gouraud.png");
    const std::string compact = compare_body(request, gouraud);
    const std::string key = R"("candidate_png_base64":")";
    const auto start = compact.find(key) + key.size();
    const auto end = compact.find('"', start);
    std::string wrapped = compact.substr(0, start);
    for (auto i = start; i < end; i += 8) {
        wrapped += compact.substr(i, std::min<std::size_t>(8, end - i));
        for (int k = 0; k < 12; ++k) wrapped += "\\n";
    }
    wrapped += compact.substr(end);
    ASSERT_GT(wrapped.size(), std::size_t{64} << 10);
    const Reply plain = plain_client_.post("/v1/compare", compact);
    ASSERT_EQ(plain.status, 200) << plain.body;
    const Reply first = cached_client_.post("/v1/compare", wrapped);
    ASSERT_EQ(first.status, 200) << first.body;
    EXPECT_EQ(first.header("x-shadelab-cache"), "miss");
    EXPECT_EQ(first.body, plain.body);
    const Reply second = cached_client_.post("/v1/compare", wrapped);
    EXPECT_EQ(second.header("x-shadelab-cache"), "hit");
    EXPECT_EQ(second.body, plain.body);
    EXPECT_EQ(cached_client_.post("/v1/render", request).header("x-shadelab-cache"), "hit");
}

TEST_F(CacheTest, HitsAndMissesAreInMetrics) {
    const std::string request = example("fill/triangle.json");
    for (int i = 0; i < 3; ++i) cached_client_.post("/v1/fill", request);
    EXPECT_EQ(metric(cached_client_, R"(shadelab_cache_requests_total{result="miss",tier="none"})"),
              "1");
    EXPECT_EQ(metric(cached_client_, R"(shadelab_cache_requests_total{result="hit",tier="local"})"),
              "2");
    EXPECT_EQ(metric(cached_client_, "shadelab_cache_entries"), "1");
    // Transform answers are not cached (microseconds): no header, no lookup.
    const Reply t = cached_client_.post("/v1/transform", example("transform/lecture_1_2.json"));
    EXPECT_EQ(t.status, 200);
    EXPECT_FALSE(t.has("x-shadelab-cache"));
}

TEST(CacheBound, TheLruStaysWithinItsBytesAndEvictsTheLeastRecentlyUsed) {
    // 64x48 fills are ~1 KB each as PNG; room for a few only.
    RunningServer server(with_cache(6000));
    Client client(server.port());
    auto fill = [](int i) {
        return R"({"width":64,"height":48,"shapes":[{"contours":[[[4,4],[60,10],[30,)" +
               std::to_string(20 + i) + R"(]]],"color":[1,0,0]}]})";
    };
    for (int i = 0; i < 12; ++i) {
        ASSERT_EQ(client.post("/v1/fill", fill(i)).status, 200);
        EXPECT_LE(std::stoull(metric(client, "shadelab_cache_bytes")), 6000u);
    }
    const auto entries = std::stoull(metric(client, "shadelab_cache_entries"));
    EXPECT_GE(entries, 1u);
    EXPECT_LT(entries, 12u);
    EXPECT_EQ(client.post("/v1/fill", fill(11)).header("x-shadelab-cache"), "hit");
    EXPECT_EQ(client.post("/v1/fill", fill(0)).header("x-shadelab-cache"), "miss");
}

TEST(RedisLost, JobRoutesAnswer503ProblemsAtOnceAndSyncRoutesStillWork) {
    const testing::RefusedPort dead;  // nothing listens there, for the whole test
    ServerConfig c = testing::test_config();
    c.redis_url = "redis://127.0.0.1:" + std::to_string(dead.port());
    c.replica_id = "lonely";
    RunningServer server(c);
    Client client(server.port());
    const auto start = std::chrono::steady_clock::now();
    const Reply ready = client.get("/readyz");
    EXPECT_EQ(ready.status, 503);
    EXPECT_EQ(ready.header("content-type"), "application/problem+json");
    EXPECT_TRUE(ready.has("retry-after"));
    const Reply submit =
        client.post("/v1/jobs", R"({"kind":"fill","request":)" + example("fill/triangle.json") + "}");
    EXPECT_EQ(submit.status, 503) << submit.body;
    EXPECT_EQ(submit.header("content-type"), "application/problem+json");
    EXPECT_TRUE(submit.has("retry-after"));
    EXPECT_EQ(submit.json()["status"], 503);
    const std::string id(32, 'a');
    for (const Reply& r : {client.get("/v1/jobs/" + id), client.get("/v1/jobs/" + id + "/result"),
                           client.post("/v1/jobs/" + id + "/cancel", ""),
                           client.request(http::verb::delete_, "/v1/jobs/" + id)}) {
        EXPECT_EQ(r.status, 503) << r.body;
        EXPECT_EQ(r.header("content-type"), "application/problem+json");
    }
    // Well under the time a hang would take: refused connections fail fast, then back off.
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
    // The synchronous routes do not need Redis.
    const Reply fill = client.post("/v1/fill", example("fill/triangle.json"));
    EXPECT_EQ(fill.status, 200);
    EXPECT_EQ(fill.header("x-shadelab-replica"), "lonely");
    EXPECT_EQ(client.get("/healthz").status, 200);
}

}  // namespace
}  // namespace shadelab::server
