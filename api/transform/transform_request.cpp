// POST /v1/transform and POST /v1/check: validation of the request (prepare_*) and the work
// (Task::run) for rotation and transform problems.
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "api/prepare_by_kind.h"
#include "api/transform/problem_json.h"
#include "core/transform/check.h"
#include "core/transform/expression.h"

namespace shadelab::api {

namespace {

/// Problems of one request: one, or a batch answered as {"results": [...]}.
class TransformTask final : public Task {
  public:
    TransformTask(std::vector<core::TransformProblem> problems, bool batch)
        : problems_(std::move(problems)), batch_(batch) {}

    std::expected<Output, Problem> run(core::RunControl& control) const override {
        JsonWriter w;
        if (batch_) w.begin_object().key("results").begin_array();
        for (std::size_t i = 0; i < problems_.size(); ++i) {
            if (control.canceled()) return std::unexpected(canceled_problem());
            write_solution(w, problems_[i], core::solve(problems_[i]));
            control.set_progress(static_cast<double>(i + 1) /
                                 static_cast<double>(problems_.size()));
        }
        if (batch_) w.end_array().end_object();
        return Output{JsonText{std::move(w).take()}};
    }

  private:
    std::vector<core::TransformProblem> problems_;
    bool batch_;
};

std::size_t step_count(const core::TransformProblem& p) { return p.steps.size(); }

}  // namespace

Prepared prepare_transform(const nlohmann::json& body, const Limits&) {
    Errors errors;
    if (!body.is_object()) {
        errors.add("", "must be an object, got " + type_phrase(body));
        return std::unexpected(errors.problem());
    }
    if (!body.contains("problems") || body["problems"].is_null()) {
        auto p = read_transform_problem(body, "", errors);
        if (!p) return std::unexpected(errors.problem());
        std::vector<core::TransformProblem> one;
        one.push_back(std::move(*p));
        return std::make_unique<TransformTask>(std::move(one), false);
    }

    // A batch: `problems`, with optional top-level convention/handedness as defaults.
    ObjectReader r(body, "", errors);
    const json* list = r.require("problems");
    const auto convention = r.one_of("convention", {"column", "row"}, "column");
    const auto handedness = r.one_of("handedness", {"right", "left"}, "right");
    for (const char* k : {"point", "rotation", "transforms"}) {
        if (r.has(k)) {
            r.find(k);
            errors.add(r.ptr(k), "not with problems: give it inside each problem of the batch");
        }
    }
    r.finish();
    core::TransformProblem defaults;
    if (convention && *convention == "row") defaults.convention = core::Convention::kRow;
    if (handedness && *handedness == "left") defaults.handedness = core::Handedness::kLeft;
    const json* arr = list ? read_array(*list, "/problems", errors, 1) : nullptr;
    if (arr && arr->size() > kMaxBatchProblems) {
        errors.add_limit("/problems", "has " + std::to_string(arr->size()) +
                                          " problems, more than the limit of " +
                                          std::to_string(kMaxBatchProblems));
        return std::unexpected(errors.problem());
    }
    std::vector<core::TransformProblem> problems;
    std::size_t steps = 0;
    if (arr) {
        problems.reserve(arr->size());
        for (std::size_t i = 0; i < arr->size(); ++i) {
            auto p =
                read_transform_problem((*arr)[i], pointer_join("/problems", i), errors, defaults);
            if (!p) continue;
            steps += step_count(*p);
            if (steps > kMaxBatchSteps) {
                errors.add_limit(pointer_join("/problems", i), "the batch has more than " +
                                                                   std::to_string(kMaxBatchSteps) +
                                                                   " transform steps in all");
                return std::unexpected(errors.problem());
            }
            problems.push_back(std::move(*p));
        }
    }
    if (!errors.empty()) return std::unexpected(errors.problem());
    return std::make_unique<TransformTask>(std::move(problems), true);
}

// ---- POST /v1/check --------------------------------------------------------------------------

namespace {

/// One entry of a student's answer: a finite number or a string in the exact syntax.
std::optional<double> read_entry(const json& v, const std::string& pointer, Errors& errors) {
    if (v.is_string()) {
        auto value = core::evaluate_expression(v.get_ref<const std::string&>());
        if (!value) {
            errors.add(pointer,
                       "is not a number in the exact syntax (integers, rationals, "
                       "sqrt(k), + - * / and parentheses): " +
                           value.error().message);
            return std::nullopt;
        }
        return *value;
    }
    if (v.is_number()) return read_number(v, pointer, errors, -1e300, 1e300);
    errors.add(pointer,
               "must be a number or a string such as \"sqrt(3)/2\", got " + type_phrase(v));
    return std::nullopt;
}

/// A JSON array of exactly `n` entries; reports and returns nullptr otherwise.
const json* fixed_array(const json& v, const std::string& pointer, std::size_t n,
                        const std::string& what, Errors& errors) {
    if (!v.is_array() || v.size() != n) {
        errors.add(pointer,
                   "must be " + what + ", got " +
                       (v.is_array() ? std::to_string(v.size()) + " elements" : type_phrase(v)));
        return nullptr;
    }
    return &v;
}

std::string pointer_of_entry(int index) {
    if (index < 16)
        return "/answer/matrix/" + std::to_string(index / 4) + "/" + std::to_string(index % 4);
    return "/answer/point/" + std::to_string(index - 16);
}

class CheckTask final : public Task {
  public:
    CheckTask(core::TransformProblem problem, core::StudentAnswer answer, double tolerance)
        : problem_(std::move(problem)), answer_(answer), tolerance_(tolerance) {}

    std::expected<Output, Problem> run(core::RunControl& control) const override {
        if (control.canceled()) return std::unexpected(canceled_problem());
        const core::Solution solution = core::solve(problem_);
        const core::NumericAnswer reference{solution.matrix, solution.point};
        const core::CheckResult r = core::check_answer(problem_, reference, answer_, tolerance_);
        // Keys in sorted order (see json_writer.h).
        JsonWriter w;
        w.begin_object();
        w.key("correct").value(r.correct);
        w.key("diagnosis").begin_array();
        for (auto m : r.diagnosis)
            w.begin_object()
                .key("code")
                .value(core::mistake_code(m))
                .key("message")
                .value(core::mistake_message(m))
                .end_object();
        w.end_array();
        w.key("entries_wrong").begin_array();
        for (const auto& e : r.wrong)
            w.begin_object()
                .key("expected")
                .value(e.expected == 0.0 ? 0.0 : e.expected)
                .key("got")
                .value(e.got == 0.0 ? 0.0 : e.got)
                .key("pointer")
                .value(pointer_of_entry(e.index))
                .end_object();
        w.end_array();
        w.key("expected");
        write_solution(w, problem_, solution);
        w.key("max_abs_error").value(r.max_abs_error);
        w.key("score").value(r.score);
        w.end_object();
        control.set_progress(1.0);
        return Output{JsonText{std::move(w).take()}};
    }

  private:
    core::TransformProblem problem_;
    core::StudentAnswer answer_;
    double tolerance_;
};

}  // namespace

Prepared prepare_check(const nlohmann::json& body, const Limits&) {
    Errors errors;
    ObjectReader r(body, "", errors);
    if (!r.valid()) return std::unexpected(errors.problem());

    std::optional<core::TransformProblem> problem;
    if (const json* p = r.require("problem")) {
        if (p->is_object() && p->contains("problems") && !(*p)["problems"].is_null())
            errors.add("/problem/problems", "a check takes one problem, not a batch");
        else
            problem = read_transform_problem(*p, "/problem", errors);
    }
    const auto tolerance = r.number("tolerance", 0.0, 1e9, 1e-3);

    core::StudentAnswer answer;
    if (const json* a = r.require("answer")) {
        ObjectReader ar(*a, "/answer", errors);
        if (const json* m = ar.find("matrix")) {
            if (const json* rows =
                    fixed_array(*m, "/answer/matrix", 4, "4 rows of 4 entries", errors)) {
                std::array<double, 16> values{};
                bool ok = true;
                for (std::size_t i = 0; i < 4; ++i) {
                    const std::string rp = pointer_join("/answer/matrix", i);
                    const json* row = fixed_array((*rows)[i], rp, 4, "a row of 4 entries", errors);
                    if (!row) {
                        ok = false;
                        continue;
                    }
                    for (std::size_t j = 0; j < 4; ++j) {
                        auto v = read_entry((*row)[j], pointer_join(rp, j), errors);
                        if (v)
                            values[i * 4 + j] = *v;
                        else
                            ok = false;
                    }
                }
                if (ok) answer.matrix = values;
            }
        }
        if (const json* pt = ar.find("point")) {
            if (const json* arr = fixed_array(*pt, "/answer/point", 3, "[x, y, z]", errors)) {
                glm::dvec3 v(0.0);
                bool ok = true;
                for (std::size_t i = 0; i < 3; ++i) {
                    auto e = read_entry((*arr)[i], pointer_join("/answer/point", i), errors);
                    if (e)
                        v[static_cast<glm::length_t>(i)] = *e;
                    else
                        ok = false;
                }
                if (ok) answer.point = v;
            }
            if (problem && !problem->point)
                errors.add("/answer/point",
                           "the problem has no point to transform (give problem.point)");
        }
        if (ar.valid() && !ar.has("matrix") && !ar.has("point"))
            errors.add("/answer", "give matrix and/or point");
        ar.finish();
    }
    r.finish();
    if (!errors.empty() || !problem || !tolerance) return std::unexpected(errors.problem());
    return std::make_unique<CheckTask>(std::move(*problem), answer, *tolerance);
}

}  // namespace shadelab::api
