// The real kinds through HTTP (fill, transform, check, problems, render): answers checked
// against independent references (point-in-triangle, the rotation written out by hand), and the
// async job result equal to the synchronous answer byte for byte.
#include "server/server.h"

#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "api/png_codec.h"
#include "tests/server/test_client.h"

namespace shadelab::server {
namespace {

using testing::Client;
using testing::Reply;

constexpr const char* kTriangle =
    R"({ "width": 64, "height": 48, "background": [1, 1, 1], "algorithm": "parity",
         "shapes": [ { "contours": [[[4, 4], [60, 10], [30, 44]]], "color": [1, 0, 0] } ] })";

constexpr const char* kLectureProblem =
    R"({ "point": [10, 0, 10], "rotation": { "axis": "x", "angle_deg": 60, "through": [5, 5, 5] },
         "convention": "column", "handedness": "right" })";

std::string phong_sphere(int size, int segments) {
    return R"({"width":)" + std::to_string(size) + R"(,"height":)" + std::to_string(size) +
           R"(,"camera":{"eye":[0,0,5],"target":[0,0,0],"up":[0,1,0]},"ambient":[0.2,0.2,0.2],)"
           R"("lights":[{"type":"point","position":[5,5,5],"intensity":[1,1,1]}],)"
           R"("objects":[{"type":"sphere","radius":1.5,"segments":)" +
           std::to_string(segments) + R"(}],"shading":"phong"})";
}

core::Image8 decode(const Reply& r) {
    const std::span<const std::uint8_t> b(reinterpret_cast<const std::uint8_t*>(r.body.data()),
                                          r.body.size());
    auto image = api::decode_png(b, api::Limits{}, "");
    EXPECT_TRUE(image.has_value());
    return image ? *image : core::Image8{};
}

/// Even-odd test of a pixel centre against a triangle, written independently of the fill.
bool centre_in_triangle(int i, int j) {
    const double px = i + 0.5, py = j + 0.5;
    const double xs[3] = {4, 60, 30}, ys[3] = {4, 10, 44};
    bool inside = false;
    for (int a = 0, b = 2; a < 3; b = a++) {
        if ((ys[a] > py) != (ys[b] > py) &&
            px < (xs[b] - xs[a]) * (py - ys[a]) / (ys[b] - ys[a]) + xs[a])
            inside = !inside;
    }
    return inside;
}

class Integration : public ::testing::Test {
protected:
    testing::RunningServer server_{testing::test_config()};
    Client client_{server_.port()};
};

TEST_F(Integration, FillTriangleMatchesAnEvenOddOracle) {
    const Reply r = client_.post("/v1/fill", kTriangle);
    ASSERT_EQ(r.status, 200) << r.body;
    const core::Image8 img = decode(r);
    ASSERT_EQ(img.width, 64);
    ASSERT_EQ(img.height, 48);
    int checked = 0;
    for (int j = 0; j < 48; ++j)
        for (int i = 0; i < 64; ++i) {
            const core::Rgb8 expected =
                centre_in_triangle(i, j) ? core::Rgb8{255, 0, 0} : core::Rgb8{255, 255, 255};
            // Centres within a hair of an edge may go either way in another formula.
            bool near_edge = false;
            for (double dx : {-0.01, 0.01})
                for (double dy : {-0.01, 0.01})
                    near_edge |= centre_in_triangle(i, j) !=
                                 centre_in_triangle(static_cast<int>(std::floor(i + dx)),
                                                    static_cast<int>(std::floor(j + dy)));
            if (near_edge) continue;
            EXPECT_EQ(img.at(i, j), expected) << i << "," << j;
            ++checked;
        }
    EXPECT_GT(checked, 2000);
}

TEST_F(Integration, TransformLectureProblemMatchesTheRotationByHand) {
    const Reply r = client_.post("/v1/transform", kLectureProblem);
    ASSERT_EQ(r.status, 200) << r.body;
    const auto j = r.json();
    // T(c) R_x(60) T(-c) applied to (10, 0, 10), c = (5, 5, 5), written out.
    const double c = std::cos(M_PI / 3), s = std::sin(M_PI / 3);
    const double y = 5 + c * (0 - 5) - s * (10 - 5), z = 5 + s * (0 - 5) + c * (10 - 5);
    EXPECT_NEAR(j["point"][0].get<double>(), 10.0, 1e-9);
    EXPECT_NEAR(j["point"][1].get<double>(), y, 1e-9);
    EXPECT_NEAR(j["point"][2].get<double>(), z, 1e-9);
    EXPECT_EQ(j["steps"].size(), 3u);
}

TEST_F(Integration, CheckAcceptsTheServicesOwnAnswerAndRefusesATransposedOne) {
    const auto solved = client_.post("/v1/transform", kLectureProblem).json();
    nlohmann::json check = {{"problem", nlohmann::json::parse(kLectureProblem)},
                            {"answer", {{"matrix", solved["matrix"]}, {"point", solved["point"]}}}};
    Reply r = client_.post("/v1/check", check.dump());
    ASSERT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(r.json()["correct"], true);
    nlohmann::json transposed = solved["matrix"];
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) transposed[a][b] = solved["matrix"][b][a];
    check["answer"] = {{"matrix", transposed}};
    r = client_.post("/v1/check", check.dump());
    ASSERT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(r.json()["correct"], false);
}

TEST_F(Integration, CheckSpeaksTheLanguageOfAcceptLanguageUnlessLangIsGiven) {
    nlohmann::json check = {{"problem", nlohmann::json::parse(kLectureProblem)},
                            {"answer", {{"point", {1, 2, 3}}}}};
    Reply r = client_.post("/v1/check", check.dump(), {{"Accept-Language", "ru-RU,ru;q=0.9,en;q=0.5"}});
    ASSERT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(r.json()["lang"], "ru");
    EXPECT_EQ(r.json()["diagnosis"][0]["message"].get<std::string>().rfind("В задаче", 0), 0u)
        << r.body;
    check["lang"] = "en";
    r = client_.post("/v1/check", check.dump(), {{"Accept-Language", "ru"}});
    EXPECT_EQ(r.json()["lang"], "en");
    check.erase("lang");
    r = client_.post("/v1/check", check.dump(), {{"Accept-Language", "de"}});
    EXPECT_EQ(r.json()["lang"], "en");
}

TEST_F(Integration, RotationProblemsAreSolvableThroughTransform) {
    const Reply set = client_.get("/v1/problems/rotation?variant=1");
    ASSERT_EQ(set.status, 200) << set.body;
    // One parsed document: a range-for over a member of the temporary json() would dangle.
    const auto problems = set.json()["problems"];
    ASSERT_FALSE(problems.empty());
    for (const auto& p : problems) {
        const Reply r = client_.post("/v1/transform", p["request"].dump());
        EXPECT_EQ(r.status, 200) << p["id"] << " " << r.body;
    }
    const Reply random = client_.get("/v1/problems/rotation?seed=7&count=3");
    ASSERT_EQ(random.status, 200);
    EXPECT_EQ(random.json()["problems"].size(), 3u);
    EXPECT_EQ(client_.get("/v1/problems/rotation?seed=7&count=3").body, random.body);
    const Reply bad = client_.get("/v1/problems/rotation?variant=3");
    EXPECT_EQ(bad.status, 422);
    EXPECT_EQ(bad.header("content-type"), "application/problem+json");
}

TEST_F(Integration, InvalidRealRequestsAre4xxWithPointers) {
    Reply r = client_.post("/v1/fill", R"({"width":64,"height":48,"shapes":[{"contours":[[[0,0],[1,1],[0,1]]],"color":[2,0,0]}]})");
    EXPECT_EQ(r.status, 422) << r.body;
    EXPECT_EQ(r.json()["errors"][0]["pointer"].get<std::string>().rfind("/shapes/0/color", 0), 0u)
        << r.body;
    r = client_.post("/v1/fill", R"({"width":100000,"height":100000,"shapes":[]})");
    EXPECT_TRUE(r.status == 413 || r.status == 422) << r.body;
    EXPECT_EQ(r.json()["errors"][0]["pointer"], "/width") << r.body;
    r = client_.post("/v1/transform", R"({"point":[1,2,3],"rotation":{"axis":[0,0,0],"angle_deg":5}})");
    EXPECT_EQ(r.status, 422) << r.body;
    r = client_.post("/v1/render", R"({"width":8,"height":8,"shadng":"phong"})");
    EXPECT_EQ(r.status, 422) << r.body;
}

TEST_F(Integration, JobResultEqualsTheSyncAnswerForRealKinds) {
    struct Case {
        const char* kind;
        std::string body;
    };
    for (const Case& c : {Case{"fill", kTriangle}, Case{"transform", kLectureProblem},
                          Case{"render", phong_sphere(48, 16)}}) {
        const Reply sync = client_.post(std::string("/v1/") + c.kind, c.body);
        ASSERT_EQ(sync.status, 200) << c.kind << " " << sync.body;
        const nlohmann::json job = {{"kind", c.kind}, {"request", nlohmann::json::parse(c.body)}};
        const Reply submitted = client_.post("/v1/jobs", job.dump());
        ASSERT_EQ(submitted.status, 202) << submitted.body;
        const std::string id = submitted.json()["id"];
        ASSERT_EQ(testing::wait_for_job(client_, id, {"succeeded", "failed"})["status"],
                  "succeeded");
        const Reply result = client_.get("/v1/jobs/" + id + "/result");
        ASSERT_EQ(result.status, 200);
        EXPECT_EQ(result.body, sync.body) << c.kind;
        EXPECT_EQ(result.header("content-type"), sync.header("content-type"));
        EXPECT_EQ(result.header("etag"), sync.header("etag"));
        if (std::string(c.kind) != "transform") {
            EXPECT_FALSE(sync.header("etag").empty());
            EXPECT_EQ(client_.get("/v1/jobs/" + id + "/result",
                                  {{"If-None-Match", sync.header("etag")}})
                          .status,
                      304);
        }
    }
}

TEST_F(Integration, CancelReachesARunningRender) {
    ServerConfig c = testing::test_config();
    c.workers = 1;
    testing::RunningServer one(std::move(c));
    Client k(one.port());
    const nlohmann::json job = {{"kind", "render"},
                                {"request", nlohmann::json::parse(phong_sphere(4096, 256))}};
    const std::string id = k.post("/v1/jobs", job.dump()).json()["id"];
    ASSERT_EQ(testing::wait_for_job(k, id, {"running", "succeeded"})["status"], "running");
    const Reply canceled = k.post("/v1/jobs/" + id + "/cancel", "");
    ASSERT_EQ(canceled.status, 200) << canceled.body;
    EXPECT_EQ(canceled.json()["status"], "canceled");
    // The single worker is free again (a transform waits for it), and the render stopped where
    // the cancel found it instead of running to its end: its progress stayed below 1.
    const Reply next = k.post("/v1/transform", kLectureProblem);
    EXPECT_EQ(next.status, 200);
    const nlohmann::json after = k.get("/v1/jobs/" + id).json();
    EXPECT_EQ(after["status"], "canceled");
    EXPECT_LT(after["progress"].get<double>(), 1.0) << after.dump();
    EXPECT_EQ(k.get("/v1/jobs/" + id + "/result").status, 409);
}

TEST_F(Integration, MetricsCountRendersAndPixels) {
    ASSERT_EQ(client_.post("/v1/render", phong_sphere(32, 8)).status, 200);
    const std::string m = client_.get("/metrics").body;
    EXPECT_NE(m.find("shadelab_renders_total 1"), std::string::npos);
    EXPECT_NE(m.find("shadelab_pixels_total 1024"), std::string::npos);
}

}  // namespace
}  // namespace shadelab::server
