#include "api/transform/problems.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "api/prepare_by_kind.h"

namespace shadelab::api {
namespace {

using Query = std::map<std::string, std::string>;
using json = nlohmann::json;

json ok(const Query& q, const Limits& limits = {}) {
    auto r = rotation_problems(q, limits);
    EXPECT_TRUE(r) << (r ? "" : r.error().to_json().dump());
    return r ? *r : json();
}

std::vector<std::string> bad(const Query& q) {
    auto r = rotation_problems(q, Limits{});
    EXPECT_FALSE(r);
    if (r) return {};
    EXPECT_EQ(r.error().status, 422);
    std::vector<std::string> out;
    for (const auto& e : r.error().errors) out.push_back(e.pointer);
    return out;
}

json solve(const json& request) {
    auto task = prepare_transform(request, Limits{});
    EXPECT_TRUE(task) << request.dump();
    if (!task) return nullptr;
    core::RunControl control;
    auto out = (*task)->run(control);
    return out ? output_json(*out) : json();
}

TEST(RotationProblems, LectureVariantsAreTheLecturesProblems) {
    const json v1 = ok({{"variant", "1"}});
    EXPECT_EQ(v1["variant"], 1);
    ASSERT_EQ(v1["problems"].size(), 3u);
    EXPECT_EQ(v1["problems"][0]["id"], "1.1");
    EXPECT_EQ(
        v1["problems"][1]["request"],
        json::parse(
            R"({"point": [10, 0, 10], "rotation": {"axis": "x", "angle_deg": 60, "through": [5, 5, 5]}})"));
    EXPECT_EQ(
        v1["problems"][2]["request"],
        json::parse(R"({"point": [10, 0, 10], "rotation": {"axis": [0, 3, 4], "angle_deg": 60}})"));
    const json v2 = ok({{"variant", "2"}});
    ASSERT_EQ(v2["problems"].size(), 3u);
    EXPECT_EQ(v2["problems"][0]["request"],
              json::parse(R"({"point": [1, 1, 10], "rotation": {"axis": "y", "angle_deg": 60}})"));
    // "по оси U" read as the Y axis through the point, and the texts say so.
    EXPECT_EQ(
        v2["problems"][1]["request"],
        json::parse(
            R"({"point": [1, 1, 10], "rotation": {"axis": "y", "angle_deg": 60, "through": [-5, -5, 5]}})"));
    EXPECT_NE(v2["problems"][1]["text_ru"].get<std::string>().find("U"), std::string::npos);
    EXPECT_NE(v2["problems"][1]["text_en"].get<std::string>().find("read as Y"), std::string::npos);
    EXPECT_EQ(
        v2["problems"][2]["request"],
        json::parse(R"({"point": [10, 0, 10], "rotation": {"axis": [0, 5, 5], "angle_deg": 60}})"));
    // Each is a valid /v1/transform body whose answer has exact forms; 1.1 gives (10, −5√3, 5).
    for (const json* v : {&v1, &v2})
        for (const auto& p : (*v)["problems"]) {
            EXPECT_FALSE(p["text_ru"].get<std::string>().empty());
            EXPECT_FALSE(p["text_en"].get<std::string>().empty());
            const json a = solve(p["request"]);
            EXPECT_TRUE(a["exact"].is_array()) << p["id"];
            EXPECT_TRUE(a["point_exact"].is_array()) << p["id"];
        }
    const json a11 = solve(v1["problems"][0]["request"]);
    EXPECT_NEAR(a11["point"][1].get<double>(), -5 * std::sqrt(3.0), 1e-12);
    EXPECT_EQ(a11["point_exact"][1], "-5*sqrt(3)");
}

TEST(RotationProblems, RandomSetsAreDeterministicAndValid) {
    const json a = ok({{"seed", "42"}, {"count", "50"}});
    EXPECT_EQ(a, ok({{"seed", "42"}, {"count", "50"}}));
    EXPECT_EQ(a["seed"], 42);
    ASSERT_EQ(a["problems"].size(), 50u);
    EXPECT_NE(a["problems"], ok({{"seed", "43"}, {"count", "50"}})["problems"]);
    // A shorter set is a prefix of a longer one with the same seed.
    const json b = ok({{"seed", "42"}, {"count", "5"}});
    for (int i = 0; i < 5; ++i) EXPECT_EQ(b["problems"][i], a["problems"][i]);
    EXPECT_EQ(ok({{"seed", "7"}})["problems"].size(), 10u);  // default count
    EXPECT_EQ(ok({{"seed", "18446744073709551615"}, {"count", "100"}})["problems"].size(), 100u);
    std::set<std::string> kinds;
    for (int seed = 0; seed < 40; ++seed) {
        const json s = ok({{"seed", std::to_string(seed)}, {"count", "25"}});
        for (const auto& p : s["problems"]) {
            const json& rot = p["request"]["rotation"];
            const double deg = rot["angle_deg"].get<double>();
            EXPECT_EQ(std::fmod(deg, 15.0), 0.0);
            EXPECT_TRUE(deg >= 15 && deg <= 345);
            for (const auto& x : p["request"]["point"]) EXPECT_TRUE(x.is_number_integer());
            kinds.insert(rot["axis"].is_string() ? (rot.contains("through") ? "through" : "named")
                                                 : "vector");
            // Small integer data with exact answers.
            const json ans = solve(p["request"]);
            ASSERT_TRUE(ans["exact"].is_array()) << p.dump();
            ASSERT_TRUE(ans["point_exact"].is_array()) << p.dump();
            EXPECT_FALSE(p["text_ru"].get<std::string>().empty());
            EXPECT_FALSE(p["text_en"].get<std::string>().empty());
        }
    }
    EXPECT_EQ(kinds.size(), 3u);
}

TEST(RotationProblems, BadParametersNameThemselves) {
    using V = std::vector<std::string>;
    EXPECT_EQ(bad({{"variant", "3"}}), V{"/variant"});
    EXPECT_EQ(bad({{"variant", "01"}}), V{"/variant"});
    EXPECT_EQ(bad({{"variant", ""}}), V{"/variant"});
    EXPECT_EQ(bad({}), V{"/variant"});
    EXPECT_EQ(bad({{"seed", "-1"}}), V{"/seed"});
    EXPECT_EQ(bad({{"seed", "abc"}}), V{"/seed"});
    EXPECT_EQ(bad({{"seed", "18446744073709551616"}}), V{"/seed"});
    EXPECT_EQ(bad({{"seed", "1"}, {"count", "0"}}), V{"/count"});
    EXPECT_EQ(bad({{"seed", "1"}, {"count", "101"}}), V{"/count"});
    EXPECT_EQ(bad({{"seed", "1"}, {"count", "1.5"}}), V{"/count"});
    EXPECT_EQ(bad({{"seed", "1"}, {"variant", "1"}}), V{"/seed"});
    EXPECT_EQ(bad({{"variant", "1"}, {"count", "3"}}), V{"/count"});
    EXPECT_EQ(bad({{"variant", "1"}, {"sed", "3"}}), V{"/sed"});
    // The limit is configurable.
    Limits small;
    small.max_random_problems = 5;
    EXPECT_FALSE(rotation_problems({{"seed", "1"}, {"count", "6"}}, small));
    EXPECT_EQ(ok({{"seed", "1"}, {"count", "5"}}, small)["problems"].size(), 5u);
}

}  // namespace
}  // namespace shadelab::api
