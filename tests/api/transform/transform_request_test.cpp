// POST /v1/transform and POST /v1/check, JSON in and out through api::prepare (no sockets).
#include <gtest/gtest.h>

#include <cmath>
#include <iterator>
#include <random>
#include <string>

#include "api/prepare_by_kind.h"
#include "api/operation.h"
#include "core/transform/expression.h"

namespace shadelab::api {
namespace {

using json = nlohmann::json;
const double kS3 = std::sqrt(3.0);

json run_ok(Kind kind, const std::string& body) {
    auto task = prepare(kind, json::parse(body), Limits{});
    EXPECT_TRUE(task) << body << "\n" << (task ? "" : task.error().to_json().dump());
    if (!task) return nullptr;
    core::RunControl control;
    auto out = (*task)->run(control);
    EXPECT_TRUE(out);
    if (!out) return nullptr;
    return output_json(*out);
}

/// The status and the pointers of the problem `body` is rejected with.
std::pair<int, std::vector<std::string>> rejected(Kind kind, const std::string& body) {
    auto task = prepare(kind, json::parse(body), Limits{});
    EXPECT_FALSE(task) << body;
    if (task) return {0, {}};
    std::vector<std::string> pointers;
    for (const auto& e : task.error().errors) pointers.push_back(e.pointer);
    return {task.error().status, pointers};
}

using Pointers = std::vector<std::string>;

double eval(const json& s) {
    auto v = core::evaluate_expression(s.get<std::string>());
    EXPECT_TRUE(v) << s;
    return v ? *v : std::nan("");
}

const char* kLecture12 = R"({"point": [10, 0, 10],
    "rotation": {"axis": "x", "angle_deg": 60, "through": [5, 5, 5]},
    "convention": "column", "handedness": "right"})";

TEST(TransformRequest, LectureProblemAsInApiMd) {
    const json a = run_ok(Kind::kTransform, kLecture12);
    EXPECT_EQ(a["convention"], "column");
    EXPECT_EQ(a["handedness"], "right");
    ASSERT_EQ(a["steps"].size(), 3u);
    EXPECT_EQ(a["steps"][0]["label"], "T(-5,-5,-5)");
    EXPECT_EQ(a["steps"][1]["label"], "R_x(60)");
    EXPECT_EQ(a["steps"][2]["label"], "T(5,5,5)");
    EXPECT_EQ(a["steps"][0]["matrix"][0], json::parse("[1, 0, 0, -5]"));
    EXPECT_EQ(a["steps"][0]["exact"][0], json::parse(R"(["1", "0", "0", "-5"])"));
    EXPECT_EQ(a["steps"][1]["exact"][1], json::parse(R"(["0", "1/2", "-sqrt(3)/2", "0"])"));
    EXPECT_EQ(a["steps"][1]["latex"],
              "\\begin{pmatrix}1 & 0 & 0 & 0 \\\\ 0 & \\frac{1}{2} & -\\frac{\\sqrt{3}}{2} & 0 "
              "\\\\ 0 & \\frac{\\sqrt{3}}{2} & \\frac{1}{2} & 0 \\\\ 0 & 0 & 0 & 1\\end{pmatrix}");
    // Hand-derived: (10, 5/2 − 5√3/2, 15/2 − 5√3/2).
    const json& p = a["point"];
    EXPECT_NEAR(p[0].get<double>(), 10, 1e-12);
    EXPECT_NEAR(p[1].get<double>(), 2.5 - 2.5 * kS3, 1e-12);
    EXPECT_NEAR(p[2].get<double>(), 7.5 - 2.5 * kS3, 1e-12);
    EXPECT_EQ(a["point_exact"][0], "10");
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(eval(a["point_exact"][i]), p[i].get<double>(), 1e-12);
    // The composite's translation column: (0, 5/2 + 5√3/2, 5/2 − 5√3/2).
    EXPECT_NEAR(a["matrix"][1][3].get<double>(), 2.5 + 2.5 * kS3, 1e-12);
    EXPECT_EQ(a["exact"][1][3], "5/2 + (5*sqrt(3))/2");
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            EXPECT_NEAR(eval(a["exact"][r][c]), a["matrix"][r][c].get<double>(), 1e-12);
    // column_major is GLM's storage order: column by column.
    ASSERT_EQ(a["column_major"].size(), 16u);
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) EXPECT_EQ(a["column_major"][c * 4 + r], a["matrix"][r][c]);
    EXPECT_NE(a["latex"].get<std::string>().find("\\begin{pmatrix}"), std::string::npos);
}

TEST(TransformRequest, RowConventionIsTransposeWithFirstStepLeftmost) {
    json body = json::parse(kLecture12);
    const json col = run_ok(Kind::kTransform, body.dump());
    body["convention"] = "row";
    const json row = run_ok(Kind::kTransform, body.dump());
    EXPECT_EQ(row["convention"], "row");
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
            EXPECT_EQ(row["matrix"][r][c], col["matrix"][c][r]);
            EXPECT_EQ(row["exact"][r][c], col["exact"][c][r]);
            EXPECT_EQ(row["steps"][0]["matrix"][r][c], col["steps"][0]["matrix"][c][r]);
        }
    EXPECT_EQ(row["steps"][0]["matrix"][3], json::parse("[-5, -5, -5, 1]"));  // last row
    EXPECT_EQ(row["column_major"], col["column_major"]);
    EXPECT_EQ(row["point"], col["point"]);
    // Row composite = S_1·S_2·S_3 (first step leftmost), p' = p·M.
    double prod[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
    for (const auto& st : row["steps"]) {
        double next[4][4] = {};
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j)
                for (int k = 0; k < 4; ++k)
                    next[i][j] += prod[i][k] * st["matrix"][k][j].get<double>();
        std::copy(&next[0][0], &next[0][0] + 16, &prod[0][0]);
    }
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            EXPECT_NEAR(prod[i][j], row["matrix"][i][j].get<double>(), 1e-12);
}

TEST(TransformRequest, HandednessLeftIsMinusAngle) {
    const json left =
        run_ok(Kind::kTransform,
               R"({"rotation": {"axis": [0, 3, 4], "angle_deg": 60}, "handedness": "left"})");
    const json minus =
        run_ok(Kind::kTransform, R"({"rotation": {"axis": [0, 3, 4], "angle_deg": -60}})");
    EXPECT_EQ(left["handedness"], "left");
    EXPECT_EQ(left["matrix"], minus["matrix"]);
    EXPECT_EQ(left["exact"], minus["exact"]);
    EXPECT_EQ(left["point"], nullptr);
    EXPECT_EQ(left["point_exact"], nullptr);
}

TEST(TransformRequest, TransformsListActsInOrder) {
    const json a = run_ok(Kind::kTransform, R"({"point": [1, 0, 0], "transforms": [
        {"translate": [1, 0, 0]}, {"scale": 3}, {"rotate": {"axis": "z", "angle_deg": 90}}]})");
    // (1,0,0) -> (2,0,0) -> (6,0,0) -> (0,6,0).
    EXPECT_EQ(a["point"], json::parse("[0, 6, 0]"));
    EXPECT_EQ(a["point_exact"], json::parse(R"(["0", "6", "0"])"));
    ASSERT_EQ(a["steps"].size(), 3u);
    EXPECT_EQ(a["steps"][1]["label"], "S(3,3,3)");
    EXPECT_EQ(a["steps"][2]["label"], "R_z(90)");
}

TEST(TransformRequest, NoExactFormForAxisNeedingSqrt14) {
    const json a =
        run_ok(Kind::kTransform,
               R"({"point": [1, 0, 0], "rotation": {"axis": [1, 2, 3], "angle_deg": 60}})");
    EXPECT_EQ(a["exact"], nullptr);
    EXPECT_EQ(a["point_exact"], nullptr);
    EXPECT_EQ(a["steps"][0]["exact"], nullptr);
    EXPECT_EQ(a["steps"][0]["label"], "R_(1,2,3)(60)");
    EXPECT_TRUE(a["matrix"][0][0].is_number());
    EXPECT_TRUE(a["point"][0].is_number());
    EXPECT_NE(a["latex"].get<std::string>().find("pmatrix"), std::string::npos);
}

TEST(TransformRequest, NullMeansAbsent) {
    const json a = run_ok(Kind::kTransform, R"({"point": null, "problems": null, "convention": null,
        "rotation": {"axis": "z", "angle_deg": 30, "through": null}})");
    EXPECT_EQ(a["point"], nullptr);
    EXPECT_EQ(a["convention"], "column");
    EXPECT_EQ(a["steps"].size(), 1u);
    EXPECT_EQ(a["exact"][0][1], "-1/2");
}

TEST(TransformRequest, BatchAnswersInOrder) {
    const json a = run_ok(Kind::kTransform, R"({"problems": [
        {"point": [10, 0, 10], "rotation": {"axis": "x", "angle_deg": 60}},
        {"point": [1, 1, 10], "rotation": {"axis": "y", "angle_deg": 60}, "convention": "row"}],
        "handedness": "left"})");
    ASSERT_EQ(a["results"].size(), 2u);
    // Left-handed default from the batch: R_x(−60)·(10,0,10) = (10, 5√3, 5).
    EXPECT_NEAR(a["results"][0]["point"][1].get<double>(), 5 * kS3, 1e-12);
    EXPECT_EQ(a["results"][0]["handedness"], "left");
    EXPECT_EQ(a["results"][1]["convention"], "row");
}

TEST(TransformRequest, ValidationPointers) {
    EXPECT_EQ(rejected(Kind::kTransform, R"({"rotation": {"axis": [0, 0, 0], "angle_deg": 60}})"),
              std::make_pair(422, Pointers{"/rotation/axis"}));
    EXPECT_EQ(rejected(Kind::kTransform, R"({"rotation": {"axis": "u", "angle_deg": 60}})"),
              std::make_pair(422, Pointers{"/rotation/axis"}));
    EXPECT_EQ(rejected(Kind::kTransform,
                       R"({"point": [1, "a", 3], "rotation": {"axis": "x", "angle_deg": 60}})"),
              std::make_pair(422, Pointers{"/point/1"}));
    EXPECT_EQ(rejected(Kind::kTransform,
                       R"({"rotation": {"axis": "x", "angle_deg": 60}, "convention": "columns"})"),
              std::make_pair(422, Pointers{"/convention"}));
    EXPECT_EQ(rejected(Kind::kTransform,
                       R"({"rotation": {"axis": "x", "angle_deg": 60}, "handedness": 1})"),
              std::make_pair(422, Pointers{"/handedness"}));
    EXPECT_EQ(
        rejected(Kind::kTransform, R"({"rotation": {"axis": "x", "angle_deg": 60}, "shadng": 1})"),
        std::make_pair(422, Pointers{"/shadng"}));
    EXPECT_EQ(rejected(Kind::kTransform, R"({"point": [1, 2, 3]})"),
              std::make_pair(422, Pointers{"/rotation"}));
    EXPECT_EQ(rejected(Kind::kTransform,
                       R"({"rotation": {"axis": "x", "angle_deg": 1}, "transforms": []})"),
              std::make_pair(422, Pointers{"/transforms"}));
    EXPECT_EQ(rejected(Kind::kTransform,
                       R"({"transforms": [{"rotate": {"axis": "x", "angle_deg": null}}]})"),
              std::make_pair(422, Pointers{"/transforms/0/rotate/angle_deg"}));
    EXPECT_EQ(rejected(Kind::kTransform, R"({"problems": []})"),
              std::make_pair(422, Pointers{"/problems"}));
    EXPECT_EQ(rejected(Kind::kTransform, R"({"problems": [{"problems": []}]})"),
              std::make_pair(422, Pointers{"/problems/0/problems", "/problems/0/rotation"}));
    EXPECT_EQ(
        rejected(
            Kind::kTransform,
            R"({"problems": [{"rotation": {"axis": "x", "angle_deg": 1}}], "point": [1, 2, 3]})"),
        std::make_pair(422, Pointers{"/point"}));
    EXPECT_EQ(rejected(Kind::kTransform,
                       R"({"problems": [{"rotation": {"axis": "x", "angle_deg": 1}}, 5]})"),
              std::make_pair(422, Pointers{"/problems/1"}));
    EXPECT_EQ(rejected(Kind::kTransform, R"([1, 2])"), std::make_pair(422, Pointers{""}));
    // Too many problems is a 413.
    json big = {{"problems", json::array()}};
    for (int i = 0; i < 1001; ++i)
        big["problems"].push_back({{"rotation", {{"axis", "x"}, {"angle_deg", 1}}}});
    EXPECT_EQ(rejected(Kind::kTransform, big.dump()).first, 413);
}

// ---- /v1/check ------------------------------------------------------------------------------

std::string check_body(const std::string& answer, const char* problem = kLecture12,
                       const std::string& extra = "") {
    return std::string(R"({"problem": )") + problem + R"(, "answer": )" + answer + extra + "}";
}

TEST(CheckRequest, ExactStringsAreRight) {
    const json a = run_ok(Kind::kCheck, check_body(R"({"matrix": [
        [1, 0, 0, 0],
        [0, "1/2", "-sqrt(3)/2", "5/2 + 5*sqrt(3)/2"],
        [0, "sqrt(3)/2", 0.5, "5/2 - (5*sqrt(3))/2"],
        [0, 0, 0, 1]],
        "point": ["10", "5/2 - 5*sqrt(3)/2", "15/2 - 5*sqrt(3)/2"]})"));
    EXPECT_EQ(a["correct"], true);
    EXPECT_EQ(a["score"], 1.0);
    EXPECT_EQ(a["entries_wrong"], json::array());
    EXPECT_EQ(a["diagnosis"], json::array());
    EXPECT_LT(a["max_abs_error"].get<double>(), 1e-12);
    EXPECT_EQ(a["expected"]["exact"][1][3], "5/2 + (5*sqrt(3))/2");
}

TEST(CheckRequest, WrongEntriesHavePointers) {
    const json a = run_ok(
        Kind::kCheck, check_body(R"({"point": [10, 0, 0]})", kLecture12, R"(, "tolerance": 0.01)"));
    EXPECT_EQ(a["correct"], false);
    ASSERT_EQ(a["entries_wrong"].size(), 2u);
    EXPECT_EQ(a["entries_wrong"][0]["pointer"], "/answer/point/1");
    EXPECT_EQ(a["entries_wrong"][1]["pointer"], "/answer/point/2");
    EXPECT_NEAR(a["entries_wrong"][0]["expected"].get<double>(), 2.5 - 2.5 * kS3, 1e-12);
    EXPECT_EQ(a["entries_wrong"][0]["got"], 0.0);
    // The matrix is asked too: missing, its 12 entries count as wrong (1 of 15 right).
    EXPECT_NEAR(a["score"].get<double>(), 1.0 / 15.0, 1e-15);
    EXPECT_EQ(a["diagnosis"][0]["code"], "matrix_missing");
}

TEST(CheckRequest, DiagnosesMistakesByCode) {
    // Transposed: the row form's matrix for a column problem.
    json a = run_ok(Kind::kCheck, check_body(R"({"matrix": [
        [1, 0, 0, 0], [0, 0.5, "sqrt(3)/2", 0], [0, "-sqrt(3)/2", 0.5, 0],
        [0, "5/2 + 5*sqrt(3)/2", "5/2 - 5*sqrt(3)/2", 1]]})"));
    ASSERT_EQ(a["diagnosis"].size(), 2u);
    EXPECT_EQ(a["diagnosis"][0]["code"], "transposed");
    EXPECT_EQ(a["diagnosis"][1]["code"], "point_missing");
    EXPECT_FALSE(a["diagnosis"][0]["message"].get<std::string>().empty());
    // Angle sign: R_x(−60) about (5,5,5) moves (10,0,10) to (10, 5/2 + 5√3/2, 15/2 + 5√3/2)
    // (p − c = (5,−5,5): y = −5/2 + 5√3/2, z = 5√3/2 + 5/2, then + c).
    a = run_ok(Kind::kCheck,
               check_body(R"({"point": [10, "5/2 + 5*sqrt(3)/2", "15/2 + 5*sqrt(3)/2"]})"));
    ASSERT_EQ(a["diagnosis"].size(), 2u);  // and matrix_missing
    EXPECT_EQ(a["diagnosis"][0]["code"], "angle_sign");
    // Translation order: T(−c)·R·T(c) rotates about −c = (−5,−5,−5): p + c = (15, 5, 15),
    // R_x: y = 5/2 − 15√3/2, z = 5√3/2 + 15/2; − c -> (10, −5/2 − 15√3/2, 5/2 + 5√3/2).
    a = run_ok(Kind::kCheck,
               check_body(R"({"point": [10, "-5/2 - 15*sqrt(3)/2", "5/2 + 5*sqrt(3)/2"]})"));
    ASSERT_EQ(a["diagnosis"].size(), 2u);  // and matrix_missing
    EXPECT_EQ(a["diagnosis"][0]["code"], "translation_order");
    // Radians for degrees: R_x(60 rad) of (10, 0, 10) about the origin.
    const std::string p11 = R"({"point": [10, 0, 10], "rotation": {"axis": "x", "angle_deg": 60}})";
    const double s = std::sin(60.0), c = std::cos(60.0);
    a = run_ok(Kind::kCheck, check_body("{\"point\": [10, " + std::to_string(-10 * s) + ", " +
                                            std::to_string(10 * c) + "]}",
                                        p11.c_str()));
    ASSERT_EQ(a["diagnosis"].size(), 2u);  // and matrix_missing
    EXPECT_EQ(a["diagnosis"][0]["code"], "radians_for_degrees");
    // Axis not normalized, lecture 1.3: with u = (0, 3, 4) raw, u·p = 40 and u×p = (30, 40, −30):
    // p' = (5, 0, 5) + (15√3, 20√3, −15√3) + (0, 3, 4)·40·1/2 = (5 + 15√3, 60 + 20√3, 85 − 15√3).
    const std::string p13 =
        R"({"point": [10, 0, 10], "rotation": {"axis": [0, 3, 4], "angle_deg": 60}})";
    a = run_ok(
        Kind::kCheck,
        check_body(R"J({"point": ["5 + 15*sqrt(3)", "60 + 20*sqrt(3)", "85 - 15*sqrt(3)"]})J",
                   p13.c_str()));
    ASSERT_EQ(a["diagnosis"].size(), 2u);  // and matrix_missing
    EXPECT_EQ(a["diagnosis"][0]["code"], "axis_not_normalized");
    // Nothing known: no mistake, only the missing matrix.
    a = run_ok(Kind::kCheck, check_body(R"({"point": [1, 2, 3]})"));
    ASSERT_EQ(a["diagnosis"].size(), 1u);
    EXPECT_EQ(a["diagnosis"][0]["code"], "matrix_missing");
}

TEST(CheckRequest, ValidationPointers) {
    const std::string good_row = "[0, 0, 0, 1]";
    auto matrix_with = [&](const std::string& entry) {
        return R"({"matrix": [[1, 0, 0, 0], [0, 1, )" + entry + R"(, 0], [0, 0, 1, 0], )" +
               good_row + "]}";
    };
    EXPECT_EQ(rejected(Kind::kCheck, check_body(matrix_with("\"sqrt(3)**2\""))),
              std::make_pair(422, Pointers{"/answer/matrix/1/2"}));
    EXPECT_EQ(rejected(Kind::kCheck, check_body(matrix_with(R"J("tan(60)")J"))),
              std::make_pair(422, Pointers{"/answer/matrix/1/2"}));
    EXPECT_EQ(rejected(Kind::kCheck, check_body(matrix_with("true"))),
              std::make_pair(422, Pointers{"/answer/matrix/1/2"}));
    EXPECT_EQ(rejected(Kind::kCheck, check_body(matrix_with("\"1/0\""))),
              std::make_pair(422, Pointers{"/answer/matrix/1/2"}));
    // Shapes are diagnoses (matrix_shape, point_shape), not errors; a row that is no array, or
    // more than 8 rows, is.
    EXPECT_EQ(rejected(Kind::kCheck, check_body(R"({"matrix": [[1, 0, 0, 0], 5, [0, 0, 1, 0], [0, 0, 0, 1]]})")),
              std::make_pair(422, Pointers{"/answer/matrix/1"}));
    EXPECT_EQ(rejected(Kind::kCheck, check_body(R"({"matrix": [[1], [1], [1], [1], [1], [1], [1], [1], [1]]})")),
              std::make_pair(422, Pointers{"/answer/matrix"}));
    EXPECT_EQ(rejected(Kind::kCheck, check_body(R"({"matrix": 4})")),
              std::make_pair(422, Pointers{"/answer/matrix"}));
    EXPECT_EQ(rejected(Kind::kCheck, check_body(R"({"point": [1, 2, 3]})", kLecture12,
                                                R"(, "lang": "de")")),
              std::make_pair(422, Pointers{"/lang"}));
    EXPECT_EQ(rejected(Kind::kCheck, check_body(R"({"point": [1, 2, 3]})", kLecture12,
                                                R"(, "credit": {"policy": "half"})")),
              std::make_pair(422, Pointers{"/credit/policy"}));
    EXPECT_EQ(rejected(Kind::kCheck, check_body(R"({"point": [1, 2, 3]})", kLecture12,
                                                R"(, "credit": {"policy": "per_mistake", "deductions": {"transposd": 0.5}})")),
              std::make_pair(422, Pointers{"/credit/deductions/transposd"}));
    EXPECT_EQ(rejected(Kind::kCheck, check_body(R"({"point": [1, 2, 3]})", kLecture12,
                                                R"(, "credit": {"policy": "per_mistake", "deductions": {"transposed": 1.5}})")),
              std::make_pair(422, Pointers{"/credit/deductions/transposed"}));
    EXPECT_EQ(rejected(Kind::kCheck, check_body(R"({"point": [1, 2, 3]})", kLecture12,
                                                R"(, "credit": {"deductions": {"transposed": 0.5}})")),
              std::make_pair(422, Pointers{"/credit/deductions"}));
    EXPECT_EQ(rejected(Kind::kCheck, check_body(R"({"point": [1, 2, 3], "matrx": 1})")),
              std::make_pair(422, Pointers{"/answer/matrx"}));
    EXPECT_EQ(rejected(Kind::kCheck,
                       check_body(R"({"point": [1, 2, 3]})", kLecture12, R"(, "tolerance": -1)")),
              std::make_pair(422, Pointers{"/tolerance"}));
    EXPECT_EQ(rejected(Kind::kCheck, check_body(R"({"point": [1, 2, 3]})",
                                                R"({"rotation": {"axis": "x", "angle_deg": 1}})")),
              std::make_pair(422, Pointers{"/answer/point"}));
    EXPECT_EQ(
        rejected(
            Kind::kCheck,
            check_body(R"({"point": [1, 2, 3]})",
                       R"({"rotation": {"axis": [0, 0, 0], "angle_deg": 1}, "point": [1, 1, 1]})")),
        std::make_pair(422, Pointers{"/problem/rotation/axis"}));
    EXPECT_EQ(rejected(Kind::kCheck, check_body(R"({"point": [1, 2, 3]})", R"({"problems": []})")),
              std::make_pair(422, Pointers{"/problem/problems"}));
    EXPECT_EQ(rejected(Kind::kCheck, R"({"answer": {"point": [1, 2, 3]}})"),
              std::make_pair(422, Pointers{"/problem"}));
}

}  // namespace
}  // namespace shadelab::api

namespace shadelab::api {
namespace {

/// Replaces one random node of `j` by a random value of another type.
void mutate(nlohmann::json& j, std::mt19937_64& rng) {
    auto pick = [&](std::size_t n) {
        return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
    };
    nlohmann::json* node = &j;
    while ((node->is_object() || node->is_array()) && !node->empty() && pick(3) != 0) {
        auto it = node->begin();
        std::advance(it, static_cast<long>(pick(node->size())));
        node = &*it;
    }
    const nlohmann::json values[] = {nullptr,
                                     true,
                                     -1,
                                     0,
                                     1e308,
                                     -1e-300,
                                     "x",
                                     "sqrt(-1)",
                                     "1/0",
                                     nlohmann::json::array(),
                                     nlohmann::json::object(),
                                     nlohmann::json::array({0, 0, 0}),
                                     nlohmann::json::array({1, 2}),
                                     "y",
                                     18446744073709551615ull,
                                     60,
                                     "row"};
    *node = values[pick(std::size(values))];
}

TEST(TransformRequest, MutatedRequestsGiveAnswersOr4xx) {
    std::mt19937_64 rng(5);
    const nlohmann::json transform = nlohmann::json::parse(R"({"point": [10, 0, 10],
        "transforms": [{"translate": [1, 2, 3]}, {"rotate": {"axis": [0, 3, 4], "angle_deg": 60,
        "through": [5, 5, 5]}}, {"scale": [1, 2, 3]}], "convention": "row", "handedness": "left"})");
    const nlohmann::json check = {
        {"problem", transform},
        {"answer",
         {{"matrix", nlohmann::json::parse(
                         R"([[1, 0, 0, 0], [0, "1/2", 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])")},
          {"point", {1, "sqrt(2)", 3}}}},
        {"tolerance", 0.01}};
    for (int i = 0; i < 3000; ++i) {
        const bool is_check = i % 2 == 1;
        nlohmann::json body = is_check ? check : transform;
        const int n = 1 + static_cast<int>(rng() % 3);
        for (int k = 0; k < n; ++k) mutate(body, rng);
        auto task = prepare(is_check ? Kind::kCheck : Kind::kTransform, body, Limits{});
        if (!task) {
            ASSERT_TRUE(task.error().status == 422 || task.error().status == 413) << body.dump();
            ASSERT_FALSE(task.error().errors.empty()) << body.dump();
            continue;
        }
        core::RunControl control;
        auto out = (*task)->run(control);
        ASSERT_TRUE(out) << body.dump();
        ASSERT_FALSE(output_text(*out).empty());
    }
}

}  // namespace
}  // namespace shadelab::api

namespace shadelab::api {
namespace {

TEST(TransformRequest, CanceledRunIs409AndRunsRepeat) {
    auto task = prepare(Kind::kTransform, nlohmann::json::parse(kLecture12), Limits{});
    ASSERT_TRUE(task);
    core::RunControl canceled;
    canceled.request_cancel();
    auto out = (*task)->run(canceled);
    ASSERT_FALSE(out);
    EXPECT_EQ(out.error().status, 409);
    // The same task runs again to the same bytes.
    core::RunControl a, b;
    EXPECT_EQ(output_text(*(*task)->run(a)),
              output_text(*(*task)->run(b)));
}

}  // namespace
}  // namespace shadelab::api

namespace shadelab::api {
namespace {

/// A random problem body: rotations about named or arbitrary axes (through a point or not), at
/// multiples of 15° (exact forms) or arbitrary angles, translations, scales, both conventions.
nlohmann::json random_problem(std::mt19937_64& rng) {
    auto coord = [&] {
        return rng() % 3 == 0 ? static_cast<double>(static_cast<int>(rng() % 2001) - 1000) / 10.0
                              : static_cast<double>(static_cast<int>(rng() % 21) - 10);
    };
    auto vec = [&] { return nlohmann::json::array({coord(), coord(), coord()}); };
    auto rotation = [&] {
        nlohmann::json r;
        const auto a = rng() % 4;
        r["axis"] = a == 3 ? nlohmann::json(nlohmann::json::array({1.0 + static_cast<double>(rng() % 4), coord(), coord()}))
                           : nlohmann::json(std::string(1, "xyz"[a]));
        r["angle_deg"] = rng() % 2 ? static_cast<double>(static_cast<int>(rng() % 49) - 24) * 15.0
                                   : coord();
        if (rng() % 2) r["through"] = vec();
        return r;
    };
    nlohmann::json p;
    if (rng() % 4) p["point"] = vec();
    if (rng() % 2) {
        p["rotation"] = rotation();
    } else {
        nlohmann::json steps = nlohmann::json::array();
        const auto n = 1 + rng() % 4;
        for (std::size_t i = 0; i < n; ++i) {
            switch (rng() % 3) {
                case 0: steps.push_back({{"translate", vec()}}); break;
                case 1: steps.push_back({{"scale", 1.0 + static_cast<double>(rng() % 8) / 4.0}}); break;
                default: steps.push_back({{"rotate", rotation()}}); break;
            }
        }
        p["transforms"] = steps;
    }
    if (rng() % 2) p["convention"] = rng() % 2 ? "row" : "column";
    if (rng() % 2) p["handedness"] = rng() % 2 ? "left" : "right";
    return p;
}

std::string run_text(Kind kind, const nlohmann::json& body) {
    auto task = prepare(kind, body, Limits{});
    EXPECT_TRUE(task) << body.dump() << (task ? "" : task.error().to_json().dump());
    if (!task) return {};
    core::RunControl control;
    auto out = (*task)->run(control);
    EXPECT_TRUE(out) << body.dump();
    return out ? output_text(*out) : std::string();
}

// The answers are written straight as text; they must be exactly the compact dump() of the
// document they describe (keys sorted, nlohmann's number format), as they were when built as
// trees: reading the text and dumping it again gives the same bytes.
TEST(TransformRequest, WrittenAnswersAreTheirOwnCanonicalDump) {
    std::mt19937_64 rng(23);
    for (int i = 0; i < 1500; ++i) {
        const nlohmann::json problem = random_problem(rng);
        const std::string one = run_text(Kind::kTransform, problem);
        ASSERT_EQ(nlohmann::json::parse(one).dump(), one) << problem.dump();
        const auto doc = nlohmann::json::parse(one);
        for (const char* key : {"column_major", "convention", "exact", "handedness", "latex",
                                "matrix", "point", "point_exact", "steps"})
            ASSERT_TRUE(doc.contains(key)) << key << " in " << one;

        nlohmann::json batch = {{"problems", {problem, random_problem(rng)}}};
        const std::string many = run_text(Kind::kTransform, batch);
        ASSERT_EQ(nlohmann::json::parse(many).dump(), many) << batch.dump();
        EXPECT_EQ(nlohmann::json::parse(many)["results"][0], doc);

        // A check of the right answer or of a transposed one (entries_wrong and diagnosis fill).
        nlohmann::json matrix = doc["matrix"];
        if (rng() % 2)
            for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c) matrix[r][c] = doc["matrix"][c][r];
        const nlohmann::json check_body = {{"problem", problem}, {"answer", {{"matrix", matrix}}}};
        const std::string checked = run_text(Kind::kCheck, check_body);
        ASSERT_EQ(nlohmann::json::parse(checked).dump(), checked) << check_body.dump();
        EXPECT_EQ(nlohmann::json::parse(checked)["expected"], doc);
    }
}

}  // namespace
}  // namespace shadelab::api
