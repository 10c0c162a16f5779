// POST /v1/check: diagnoses of generated problems, credit policies, texts, parts and notation.
// The mistaken answers are built by hand (mistakes_by_hand.h), never by the checker's own code.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <string>

#include "api/prepare_by_kind.h"
#include "api/operation.h"
#include "api/transform/check_text.h"
#include "api/transform/problem_json.h"
#include "api/transform/problems.h"
#include "core/transform/check.h"
#include "tests/api/transform/mistakes_by_hand.h"

namespace shadelab::api {
namespace {

using json = nlohmann::json;
using testing::HandAnswer;
using testing::HandProblem;

json problems(const std::map<std::string, std::string>& q) {
    auto r = rotation_problems(q, Limits{});
    EXPECT_TRUE(r) << (r ? "" : r.error().to_json().dump());
    return r ? *r : json::object();
}

json run_ok(const json& body) {
    auto task = prepare(Kind::kCheck, body, Limits{});
    EXPECT_TRUE(task) << body.dump() << "\n" << (task ? "" : task.error().to_json().dump());
    if (!task) return nullptr;
    core::RunControl control;
    auto out = (*task)->run(control);
    EXPECT_TRUE(out);
    return out ? output_json(*out) : json();
}

json matrix_json(const std::array<double, 16>& rows) {
    json m = json::array();
    for (int r = 0; r < 4; ++r) {
        json row = json::array();
        for (int c = 0; c < 4; ++c) row.push_back(rows[static_cast<std::size_t>(r * 4 + c)]);
        m.push_back(row);
    }
    return m;
}

json answer_json(const HandAnswer& a) {
    return {{"matrix", matrix_json(a.rows)}, {"point", {a.point.x, a.point.y, a.point.z}}};
}

std::set<std::string> codes_of(const json& diagnosis) {
    std::set<std::string> out;
    for (const auto& d : diagnosis) out.insert(d["code"].get<std::string>());
    return out;
}

std::vector<json> generated(int seeds, int count) {
    std::vector<json> out;
    for (int seed = 0; seed < seeds; ++seed) {
        // One document per seed: a range-for over a member of a temporary would dangle.
        const json set = problems({{"seed", std::to_string(seed)}, {"count", std::to_string(count)}});
        for (const auto& p : set["problems"]) out.push_back(p);
    }
    return out;
}

// ---- The generator -----------------------------------------------------------------------------

TEST(Generator, NeverHidesADiagnosableMistake) {
    int problems_seen = 0;
    std::map<std::string, int> kinds;
    for (const json& p : generated(500, 20)) {
        ++problems_seen;
        ++kinds[p["kind"].get<std::string>()];
        const HandProblem h = HandProblem::from_request(p["request"]);
        const double a = std::fmod(h.angle_deg, 360.0);
        ASSERT_TRUE(a != 0 && a != 180) << p.dump();
        const HandAnswer right = *testing::hand_answer(h, {});
        // Not symmetric: a transposed answer can be told from a right one.
        HandAnswer t = right;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) t.rows[r * 4 + c] = right.rows[c * 4 + r];
        ASSERT_GT(testing::hand_distance(right, t, false), 0.01) << p.dump();
        // The point is moved (not on the axis), the centre is off the axis.
        ASSERT_GT(glm::length(right.point - h.point), 0.01) << p.dump();
        if (h.centre) {
            ASSERT_GT(glm::length(glm::cross(glm::normalize(h.axis), *h.centre)), 1e-9) << p.dump();
        }
        // Every mistake alone changes the matrix; all sets of up to two give different answers.
        const auto sets = testing::hand_sets(h, 2);
        std::vector<HandAnswer> answers;
        for (const auto& s : sets) {
            const HandAnswer x = *testing::hand_answer(h, s);
            if (s.size() == 1) {
                ASSERT_GT(testing::hand_distance(x, right, false), 0.01)
                    << *s.begin() << " hides in " << p.dump();
            }
            for (std::size_t j = 0; j < answers.size(); ++j)
                ASSERT_GT(testing::hand_distance(x, answers[j], true), 0.01) << p.dump();
            answers.push_back(x);
        }
    }
    EXPECT_EQ(problems_seen, 10000);
    for (const char* k : {"x", "y", "z", "point", "arbitrary"}) EXPECT_GT(kinds[k], 1500) << k;
}

TEST(Generator, TheCheckerRefusesWhatTheGeneratorRefuses) {
    // The lecture's own problems pass; 180° about Y through the origin, and a centre on the axis,
    // hide mistakes.
    const json lecture = problems({{"variant", "1"}});
    for (const auto& p : lecture["problems"]) {
        Errors e;
        EXPECT_FALSE(hides_a_mistake(*read_transform_problem(p["request"], "", e))) << p["id"];
    }
    Errors e;
    EXPECT_TRUE(hides_a_mistake(*read_transform_problem(
        json::parse(R"({"point": [1, 2, 3], "rotation": {"axis": "y", "angle_deg": 180}})"), "", e)));
    EXPECT_TRUE(hides_a_mistake(*read_transform_problem(
        json::parse(R"({"point": [1, 2, 3], "rotation": {"axis": "y", "angle_deg": 60, "through": [0, 4, 0]}})"),
        "", e)));
    EXPECT_TRUE(hides_a_mistake(*read_transform_problem(
        json::parse(R"({"point": [0, 5, 0], "rotation": {"axis": "y", "angle_deg": 60}})"), "", e)));
}

TEST(Generator, FiltersAreHonoured) {
    const json s = problems({{"seed", "3"}, {"kinds", "x:2,point:1,arbitrary:2"}, {"angles", "30,90"}});
    ASSERT_EQ(s["problems"].size(), 5u);
    EXPECT_EQ(s["count"], 5);
    EXPECT_EQ(s["kinds"], json::parse(R"(["x", "point", "arbitrary"])"));
    EXPECT_EQ(s["angles"], json::parse("[30, 90]"));
    const char* order[] = {"x", "x", "point", "arbitrary", "arbitrary"};
    for (int i = 0; i < 5; ++i) {
        const json& p = s["problems"][i];
        EXPECT_EQ(p["kind"], order[i]);
        const json& rot = p["request"]["rotation"];
        const int a = rot["angle_deg"].get<int>();
        EXPECT_TRUE(a == 30 || a == 90) << a;
        if (p["kind"] == "x") {
            EXPECT_EQ(rot["axis"], "x");
        }
        if (p["kind"] == "point") {
            EXPECT_TRUE(rot.contains("through"));
        }
        if (p["kind"] == "arbitrary") {
            EXPECT_TRUE(rot["axis"].is_array());
        }
    }
    // Without counts: kinds drawn among those listed, and a shorter set is a prefix.
    const json a = problems({{"seed", "9"}, {"count", "30"}, {"kinds", "y,z"}, {"angles", "45"}});
    const json b = problems({{"seed", "9"}, {"count", "4"}, {"kinds", "y,z"}, {"angles", "45"}});
    std::set<std::string> seen;
    for (const auto& p : a["problems"]) {
        seen.insert(p["kind"].get<std::string>());
        EXPECT_EQ(p["request"]["rotation"]["angle_deg"], 45);
    }
    EXPECT_EQ(seen, (std::set<std::string>{"y", "z"}));
    for (int i = 0; i < 4; ++i) EXPECT_EQ(b["problems"][i], a["problems"][i]);
}

TEST(Generator, BadFiltersNameTheParameter) {
    auto pointers = [](const std::map<std::string, std::string>& q) {
        auto r = rotation_problems(q, Limits{});
        EXPECT_FALSE(r);
        std::vector<std::string> out;
        if (!r) {
            EXPECT_EQ(r.error().status, 422);
            for (const auto& e : r.error().errors) out.push_back(e.pointer);
        }
        return out;
    };
    using V = std::vector<std::string>;
    EXPECT_EQ(pointers({{"seed", "1"}, {"kinds", "w"}}), V{"/kinds"});
    EXPECT_EQ(pointers({{"seed", "1"}, {"kinds", "x,x"}}), V{"/kinds"});
    EXPECT_EQ(pointers({{"seed", "1"}, {"kinds", "x:1,y"}}), V{"/kinds"});
    EXPECT_EQ(pointers({{"seed", "1"}, {"kinds", "x:0"}}), V{"/kinds"});
    EXPECT_EQ(pointers({{"seed", "1"}, {"kinds", "x:60,y:41"}}), V{"/kinds"});
    EXPECT_EQ(pointers({{"seed", "1"}, {"kinds", "x:2"}, {"count", "2"}}), V{"/count"});
    EXPECT_EQ(pointers({{"seed", "1"}, {"angles", "180"}}), V{"/angles"});
    EXPECT_EQ(pointers({{"seed", "1"}, {"angles", "0"}}), V{"/angles"});
    EXPECT_EQ(pointers({{"seed", "1"}, {"angles", "360"}}), V{"/angles"});
    EXPECT_EQ(pointers({{"seed", "1"}, {"angles", "10"}}), V{"/angles"});
    EXPECT_EQ(pointers({{"seed", "1"}, {"angles", ""}}), V{"/angles"});
    EXPECT_EQ(pointers({{"variant", "1"}, {"kinds", "x"}}), V{"/kinds"});
    auto r = rotation_problems({{"seed", "1"}, {"angles", "180"}}, Limits{});
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().errors[0].message.find("\"180\""), std::string::npos);
}

TEST(Generator, SeedsAreStable) {
    // Pinned: a change of the generator changes every class's variants, so it must be deliberate.
    const json s = problems({{"seed", "2026"}, {"count", "3"}});
    EXPECT_EQ(s["problems"][0]["request"].dump() + s["problems"][1]["request"].dump() +
                  s["problems"][2]["request"].dump(),
              std::string(R"J({"point":[1,-7,-7],"rotation":{"angle_deg":285,"axis":"y"}})J"
                          R"J({"point":[-6,-5,10],"rotation":{"angle_deg":330,"axis":[1,-5,1]}})J"
                          R"J({"point":[-2,7,2],"rotation":{"angle_deg":135,"axis":"z"}})J"));
}

// ---- Credit --------------------------------------------------------------------------------------

struct Policy {
    const char* name;
    json credit;
};

std::vector<Policy> policies() {
    std::vector<Policy> out = {
        {"per_entry", {{"policy", "per_entry"}}},
        {"all_or_nothing", {{"policy", "all_or_nothing"}}},
        {"per_mistake", {{"policy", "per_mistake"}}},
    };
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> d(0.0, 0.6);
    json deductions = json::object();
    for (const auto& c : testing::kHandCodes) deductions[c] = std::round(d(rng) * 100) / 100;
    out.push_back({"per_mistake random", {{"policy", "per_mistake"}, {"deductions", deductions}}});
    return out;
}

TEST(Credit, MoreMistakesNeverScoreMoreThanFewerOfTheSameKinds) {
    const auto pols = policies();
    int pairs = 0;
    for (const json& p : generated(40, 5)) {
        const HandProblem h = HandProblem::from_request(p["request"]);
        const auto sets = testing::hand_sets(h, 3);
        std::vector<std::vector<double>> scores(sets.size());
        for (std::size_t i = 0; i < sets.size(); ++i) {
            const json answer = answer_json(*testing::hand_answer(h, sets[i]));
            for (const auto& pol : pols) {
                const json r =
                    run_ok({{"problem", p["request"]}, {"answer", answer}, {"credit", pol.credit}});
                // The diagnosis recognises exactly the mistakes made.
                ASSERT_EQ(codes_of(r["diagnosis"]), sets[i]) << p.dump();
                ASSERT_EQ(r["correct"], sets[i].empty());
                // The points lost add up to 1 - score, each with a reason.
                double lost = 0;
                for (const auto& l : r["credit"]["lost"]) {
                    lost += l["points"].get<double>();
                    EXPECT_FALSE(l["message"].get<std::string>().empty());
                }
                EXPECT_NEAR(lost, 1.0 - r["score"].get<double>(), 1e-9) << r["credit"].dump();
                scores[i].push_back(r["score"].get<double>());
            }
        }
        for (std::size_t a = 0; a < sets.size(); ++a)
            for (std::size_t b = 0; b < sets.size(); ++b) {
                if (a == b || !std::includes(sets[b].begin(), sets[b].end(), sets[a].begin(),
                                             sets[a].end()))
                    continue;
                ++pairs;
                for (std::size_t k = 0; k < pols.size(); ++k)
                    ASSERT_LE(scores[b][k], scores[a][k] + 1e-12)
                        << pols[k].name << ": " << sets[b].size() << " mistakes score more than "
                        << sets[a].size() << " in " << p.dump();
            }
    }
    EXPECT_GT(pairs, 5000);
}

const json kLecture12 = json::parse(
    R"({"point": [10, 0, 10], "rotation": {"axis": "x", "angle_deg": 60, "through": [5, 5, 5]}})");

HandAnswer lecture_12(const std::set<std::string>& mistakes) {
    return *testing::hand_answer(HandProblem::from_request(kLecture12), mistakes);
}

TEST(Credit, PoliciesOnTheLecturesProblem) {
    // Transposed, point right. Informative entries wrong (counted by hand): (1,2), (2,1) of the
    // block and (1,3), (2,3) of the translation column, which the transpose moved to the fixed row:
    // 11 of 15 right.
    const json t = answer_json(lecture_12({"transposed"}));
    json r = run_ok({{"problem", kLecture12}, {"answer", t}});
    EXPECT_EQ(r["credit"]["policy"], "per_entry");
    EXPECT_EQ(r["credit"]["entries_total"], 15);
    EXPECT_EQ(r["credit"]["entries_right"], 11);
    EXPECT_NEAR(r["score"].get<double>(), 11.0 / 15.0, 1e-12);
    // Listed, the fixed row's wrong entries too (they cost nothing: 0 points, named).
    EXPECT_EQ(r["entries_wrong"].size(), 6u);
    ASSERT_EQ(r["credit"]["lost"].size(), 2u);
    EXPECT_EQ(r["credit"]["lost"][0]["code"], "entries_wrong");
    EXPECT_EQ(r["credit"]["lost"][0]["pointers"].size(), 4u);
    EXPECT_EQ(r["credit"]["lost"][1]["code"], "fixed_row_wrong");
    EXPECT_EQ(r["credit"]["lost"][1]["points"], 0.0);
    // per_mistake: transposed costs 0.5 by default, 0.25 when the assignment says so.
    r = run_ok({{"problem", kLecture12}, {"answer", t}, {"credit", {{"policy", "per_mistake"}}}});
    EXPECT_EQ(r["score"], 0.5);
    EXPECT_EQ(r["credit"]["lost"][0]["code"], "transposed");
    r = run_ok({{"problem", kLecture12},
                {"answer", t},
                {"credit", {{"policy", "per_mistake"}, {"deductions", {{"transposed", 0.25}}}}}});
    EXPECT_EQ(r["score"], 0.75);
    r = run_ok({{"problem", kLecture12}, {"answer", t}, {"credit", {{"policy", "all_or_nothing"}}}});
    EXPECT_EQ(r["score"], 0.0);
    EXPECT_EQ(r["credit"]["lost"][0]["code"], "not_correct");
    // The issue's class: transposed, radians, both. Two mistakes never score more than one.
    const json d = answer_json(lecture_12({"radians_for_degrees"}));
    const json both = answer_json(lecture_12({"transposed", "radians_for_degrees"}));
    const double st = run_ok({{"problem", kLecture12}, {"answer", t}})["score"];
    const double sd = run_ok({{"problem", kLecture12}, {"answer", d}})["score"];
    const double sb = run_ok({{"problem", kLecture12}, {"answer", both}})["score"];
    EXPECT_LE(sb, std::min(st, sd));
    // per_mistake, both: 1 - 0.5 - 0.5 = 0, and the second deduction is what was left.
    r = run_ok({{"problem", kLecture12}, {"answer", both}, {"credit", {{"policy", "per_mistake"}}}});
    EXPECT_EQ(r["score"], 0.0);
    ASSERT_EQ(r["credit"]["lost"].size(), 3u);
    EXPECT_EQ(r["credit"]["lost"][0]["points"], 0.5);
    EXPECT_EQ(r["credit"]["lost"][1]["points"], 0.5);
    EXPECT_EQ(r["credit"]["lost"][2]["code"], "fixed_row_wrong");
}

TEST(Credit, MistakesThatCancelEarnNothing) {
    // About X through the origin, transposed + angle_sign gives back the right matrix; the point
    // (of the opposite rotation) is wrong but for its x. The block's two sine entries are right
    // only because the mistakes cancel: no credit for them (15 - 2 of the point - 2 = 11), less
    // than transposed alone (13).
    const json prob = json::parse(R"({"point": [1, 2, 3], "rotation": {"axis": "x", "angle_deg": 60}})");
    const HandProblem h = HandProblem::from_request(prob);
    const json both = answer_json(*testing::hand_answer(h, {"transposed", "angle_sign"}));
    const json r = run_ok({{"problem", prob}, {"answer", both}});
    EXPECT_EQ(codes_of(r["diagnosis"]), (std::set<std::string>{"transposed", "angle_sign"}));
    EXPECT_EQ(r["credit"]["entries_right"], 11);
    bool cancelled = false;
    for (const auto& l : r["credit"]["lost"])
        if (l["code"] == "entries_cancelled") {
            cancelled = true;
            EXPECT_EQ(l["pointers"], json::parse(R"(["/answer/matrix/1/2", "/answer/matrix/2/1"])"));
        }
    EXPECT_TRUE(cancelled);
    const json one = answer_json(*testing::hand_answer(h, {"transposed"}));
    EXPECT_LT(r["score"].get<double>(), run_ok({{"problem", prob}, {"answer", one}})["score"].get<double>());
}

// ---- Every part, shapes, new mistakes -------------------------------------------------------------

TEST(CheckParts, EveryAskedPartIsRequired) {
    const HandAnswer right = lecture_12({});
    json r = run_ok({{"problem", kLecture12}, {"answer", {{"matrix", matrix_json(right.rows)}}}});
    EXPECT_EQ(r["correct"], false);
    EXPECT_EQ(codes_of(r["diagnosis"]), std::set<std::string>{"point_missing"});
    EXPECT_NEAR(r["score"].get<double>(), 12.0 / 15.0, 1e-12);
    EXPECT_NE(r["diagnosis"][0]["message"].get<std::string>().find("(10, 0, 10)"), std::string::npos);
    r = run_ok({{"problem", kLecture12}, {"answer", {{"point", {right.point.x, right.point.y, right.point.z}}}}});
    EXPECT_EQ(codes_of(r["diagnosis"]), std::set<std::string>{"matrix_missing"});
    EXPECT_NEAR(r["score"].get<double>(), 3.0 / 15.0, 1e-12);
    r = run_ok({{"problem", kLecture12}, {"answer", json::object()}});
    EXPECT_EQ(codes_of(r["diagnosis"]), (std::set<std::string>{"matrix_missing", "point_missing"}));
    EXPECT_EQ(r["score"], 0.0);
    // A 3x3 where the 4x4 is asked, and a point of 4: named as such; the other part still graded.
    r = run_ok({{"problem", kLecture12},
                {"answer", json::parse(R"({"matrix": [[1, 0, 0], [0, 0.5, "-sqrt(3)/2"], [0, "sqrt(3)/2", 0.5]],
                                          "point": [1, 2, 3, 1]})")}});
    EXPECT_EQ(codes_of(r["diagnosis"]), (std::set<std::string>{"matrix_shape", "point_shape"}));
    const std::string m = r["diagnosis"][0]["message"];
    EXPECT_NE(m.find("3 rows of 3 entries"), std::string::npos) << m;
    EXPECT_NE(m.find("4×4"), std::string::npos) << m;
    r = run_ok({{"problem", kLecture12},
                {"answer", {{"matrix", json::parse(R"([[1, 0, 0], [0, 1, 0], [0, 0, 1]])")},
                            {"point", {right.point.x, right.point.y, right.point.z}}}}});
    EXPECT_NEAR(r["score"].get<double>(), 3.0 / 15.0, 1e-12);
    // Without a point in the problem, 12 entries.
    const json no_point = json::parse(R"({"rotation": {"axis": "x", "angle_deg": 60, "through": [5, 5, 5]}})");
    r = run_ok({{"problem", no_point}, {"answer", {{"matrix", matrix_json(right.rows)}}}});
    EXPECT_EQ(r["correct"], true);
    EXPECT_EQ(r["credit"]["entries_total"], 12);
}

TEST(CheckMistakes, NewCodesOnTheLecturesProblem) {
    // Through-point ignored: R_x(60) about the origin.
    json r = run_ok({{"problem", kLecture12}, {"answer", answer_json(lecture_12({"through_point_ignored"}))}});
    EXPECT_EQ(codes_of(r["diagnosis"]), std::set<std::string>{"through_point_ignored"});
    // The row-vector form with the translation kept in the last column, asked in the row
    // convention: the translation misplaced.
    json row = kLecture12;
    row["convention"] = "row";
    HandAnswer a = lecture_12({});
    // Row form by hand: the transpose of the column matrix, then the translation moved back up.
    std::array<double, 16> rows{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) rows[i * 4 + j] = a.rows[j * 4 + i];
    for (int i = 0; i < 3; ++i) {
        rows[i * 4 + 3] = rows[12 + i];
        rows[12 + i] = 0;
    }
    r = run_ok({{"problem", row}, {"answer", {{"matrix", matrix_json(rows)}, {"point", {a.point.x, a.point.y, a.point.z}}}}});
    EXPECT_EQ(codes_of(r["diagnosis"]), std::set<std::string>{"translation_misplaced"});
    // The same matrix in the column convention: block transposed, translation in the last column.
    r = run_ok({{"problem", kLecture12}, {"answer", {{"matrix", matrix_json(rows)}, {"point", {a.point.x, a.point.y, a.point.z}}}}});
    EXPECT_EQ(codes_of(r["diagnosis"]), (std::set<std::string>{"transposed", "translation_misplaced"}));
    // The inverse of a composite: T(1,2,3) after R_z(90) undone, R_z(-90)·T(-1,-2,-3).
    const json list = json::parse(R"({"point": [1, 0, 0], "transforms": [
        {"rotate": {"axis": "z", "angle_deg": 90}}, {"translate": [1, 2, 3]}]})");
    // R_z(-90) = [[0,1,0],[-1,0,0],[0,0,1]]; R_z(-90)·(-1,-2,-3) = (-2, 1, -3); the point (1,0,0)
    // maps to R_z(-90)·(0,-2,-3) = (-2, 0, -3).
    r = run_ok({{"problem", list},
                {"answer", json::parse(R"({"matrix": [[0, 1, 0, -2], [-1, 0, 0, 1], [0, 0, 1, -3], [0, 0, 0, 1]],
                                          "point": [-2, 0, -3]})")}});
    EXPECT_EQ(codes_of(r["diagnosis"]), std::set<std::string>{"inverse"});
}

// ---- Texts -----------------------------------------------------------------------------------------

std::string message_of(const json& r, const std::string& code) {
    for (const auto& d : r["diagnosis"])
        if (d["code"] == code) return d["message"];
    ADD_FAILURE() << code << " not in " << r["diagnosis"].dump();
    return {};
}

TEST(CheckTexts, MessagesNameTheProblemsOwnNumbers) {
    // Degrees as radians on a 90° problem: the message speaks of 90°, not of the lecture's 60°.
    const json p90 = json::parse(R"({"point": [1, 2, 3], "rotation": {"axis": "z", "angle_deg": 90}})");
    const HandProblem h = HandProblem::from_request(p90);
    json r = run_ok({{"problem", p90}, {"answer", answer_json(*testing::hand_answer(h, {"radians_for_degrees"}))}});
    std::string m = message_of(r, "radians_for_degrees");
    EXPECT_NE(m.find("90 radians"), std::string::npos) << m;
    EXPECT_NE(m.find("pi/2"), std::string::npos) << m;
    EXPECT_NE(m.find("cos 90° = 0, sin 90° = 1"), std::string::npos) << m;
    EXPECT_EQ(m.find("60"), std::string::npos) << m;
    // 90 rad = 5156.62°, 116.62° once 14 whole turns are removed.
    EXPECT_NE(m.find("116.62"), std::string::npos) << m;
    // The unnormalized axis of variant 2 problem 3, (0, 5, 5): its own length and unit vector.
    const json p23 = json::parse(R"({"point": [10, 0, 10], "rotation": {"axis": [0, 5, 5], "angle_deg": 60}})");
    r = run_ok({{"problem", p23},
                {"answer", answer_json(*testing::hand_answer(HandProblem::from_request(p23), {"axis_not_normalized"}))}});
    m = message_of(r, "axis_not_normalized");
    EXPECT_NE(m.find("(0, 5, 5)"), std::string::npos) << m;
    EXPECT_NE(m.find("5*sqrt(2)"), std::string::npos) << m;
    EXPECT_NE(m.find("(0, sqrt(2)/2, sqrt(2)/2)"), std::string::npos) << m;
    EXPECT_EQ(m.find("(0, 3, 4)"), std::string::npos) << m;
    // Transposed, lecture 1.2: the entries that differ and their right values.
    r = run_ok({{"problem", kLecture12}, {"answer", answer_json(lecture_12({"transposed"}))}});
    m = message_of(r, "transposed");
    EXPECT_NE(m.find("row 2, column 3 should be -sqrt(3)/2"), std::string::npos) << m;
    // Translation order: the centre and the matrices written with it.
    r = run_ok({{"problem", kLecture12}, {"answer", answer_json(lecture_12({"translation_order"}))}});
    m = message_of(r, "translation_order");
    EXPECT_NE(m.find("T(5,5,5)·R·T(-5,-5,-5)"), std::string::npos) << m;
    EXPECT_NE(m.find("(-5, -5, -5)"), std::string::npos) << m;
    // Russian.
    r = run_ok({{"problem", kLecture12}, {"answer", answer_json(lecture_12({"transposed"}))}, {"lang", "ru"}});
    EXPECT_EQ(r["lang"], "ru");
    m = message_of(r, "transposed");
    EXPECT_NE(m.find("Матрица транспонирована"), std::string::npos) << m;
    EXPECT_NE(m.find("строка 2, столбец 3: верно -sqrt(3)/2"), std::string::npos) << m;
    r = run_ok({{"problem", p90}, {"answer", answer_json(*testing::hand_answer(h, {"radians_for_degrees"}))}, {"lang", "ru"}});
    m = message_of(r, "radians_for_degrees");
    EXPECT_NE(m.find("90 радиан"), std::string::npos) << m;
    for (const auto& l : r["credit"]["lost"]) EXPECT_NE(l["message"].get<std::string>().find("элемент"), std::string::npos);
}

TEST(CheckTexts, AcceptLanguage) {
    EXPECT_EQ(language_from_accept("ru-RU,ru;q=0.9,en;q=0.8"), Lang::kRu);
    EXPECT_EQ(language_from_accept("en-US,en;q=0.9,ru;q=0.8"), Lang::kEn);
    EXPECT_EQ(language_from_accept("de-DE, ru;q=0.5"), Lang::kRu);
    EXPECT_EQ(language_from_accept("fr, de"), std::nullopt);
    EXPECT_EQ(language_from_accept(""), std::nullopt);
    EXPECT_EQ(language_from_accept("en;q=0.2, RU;q=0.7"), Lang::kRu);
    EXPECT_EQ(language_from_accept("ru;q=0, *"), Lang::kEn);
}

// ---- Notation ----------------------------------------------------------------------------------------

TEST(CheckNotation, StudentsWriteTheLecturesValues) {
    const json r = run_ok({{"problem", kLecture12},
                           {"answer", json::parse(R"J({"matrix": [
        ["1", 0, 0, 0],
        [0, "cos(pi/3)", "-sin(60deg)", "5/2 + 5*sqrt(3)/2"],
        [0, "sin(60°)", "cos(60 deg)", "5/2 − 5·sqrt(3)/2"],
        [0, 0, 0, "cos(0)"]],
        "point": ["10", "5/2 - 5*sqrt(3)/2", "15/2 - 5*sin(pi/3)"]})J")}});
    EXPECT_EQ(r["correct"], true) << r.dump();
    auto rejected = [](const json& entry) {
        json m = json::parse("[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]");
        m[1][2] = entry;
        auto task = prepare(Kind::kCheck, {{"problem", kLecture12}, {"answer", {{"matrix", m}}}}, Limits{});
        EXPECT_FALSE(task) << entry;
        return task ? std::string() : task.error().errors.at(0).pointer + " " + task.error().errors.at(0).message;
    };
    std::string e = rejected("tan(pi/4)");
    EXPECT_EQ(e.rfind("/answer/matrix/1/2 ", 0), 0u) << e;
    EXPECT_NE(e.find("\"tan(pi/4)\""), std::string::npos) << e;
    EXPECT_NE(e.find("tan"), std::string::npos) << e;
    e = rejected("cos(pi/3");
    EXPECT_NE(e.find("missing ')'"), std::string::npos) << e;
    EXPECT_NE(e.find("read so far: \"cos(pi/3\""), std::string::npos) << e;
    e = rejected("2sqrt(3)");
    EXPECT_NE(e.find("'*'"), std::string::npos) << e;
}

}  // namespace
}  // namespace shadelab::api
