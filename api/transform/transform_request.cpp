// POST /v1/transform and POST /v1/check: validation of the request (prepare_*) and the work
// (Task::run) for rotation and transform problems.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string_view>
#include <utility>
#include <vector>

#include "api/prepare_by_kind.h"
#include "api/transform/check_text.h"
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

/// The keys `credit.deductions` accepts: every diagnosis code.
constexpr std::string_view kDeductionCodes[] = {
    "transposed",         "angle_sign",     "radians_for_degrees",   "translation_order",
    "axis_not_normalized", "inverse",       "translation_misplaced", "through_point_ignored",
    "matrix_missing",     "point_missing",  "matrix_shape",          "point_shape"};

/// Most rows, and entries per row, a mis-shaped matrix (or point) may have.
constexpr std::size_t kMaxShape = 8;

/// The `credit` object: a policy and, for per_mistake, deductions per code.
struct CreditOptions {
    std::string policy = "per_entry";
    std::map<std::string, double> deductions;
};

std::optional<CreditOptions> read_credit(const json& v, const std::string& pointer,
                                         Errors& errors) {
    ObjectReader r(v, pointer, errors);
    if (!r.valid()) return std::nullopt;
    CreditOptions out;
    const auto policy =
        r.one_of("policy", {"per_entry", "all_or_nothing", "per_mistake"}, "per_entry");
    bool ok = policy.has_value();
    if (policy) out.policy = *policy;
    if (const json* d = r.find("deductions")) {
        const std::string dp = pointer + "/deductions";
        if (policy && *policy != "per_mistake") {
            errors.add(dp, "only with policy per_mistake");
            ok = false;
        }
        ObjectReader dr(*d, dp, errors);
        if (!dr.valid()) ok = false;
        for (std::string_view code : kDeductionCodes) {
            if (!dr.has(code)) continue;
            const auto x = dr.number(code, 0.0, 1.0);
            if (x)
                out.deductions[std::string(code)] = *x;
            else
                ok = false;
        }
        dr.finish();
        if (d->is_object())
            for (auto it = d->begin(); it != d->end(); ++it)
                if (!out.deductions.contains(it.key())) ok = false;
    }
    r.finish();
    if (!ok) return std::nullopt;
    return out;
}

/// One entry of a student's answer: a finite number or a string in the students' syntax.
std::optional<double> read_entry(const json& v, const std::string& pointer, Errors& errors) {
    if (v.is_string()) {
        const auto& text = v.get_ref<const std::string&>();
        auto value = core::read_expression(text);
        if (!value) {
            const std::string shown = text.size() > 64 ? text.substr(0, 64) + "…" : text;
            errors.add(pointer, "cannot read \"" + shown + "\": " + value.error().message);
            return std::nullopt;
        }
        return value->value;
    }
    if (v.is_number()) return read_number(v, pointer, errors, -1e300, 1e300);
    errors.add(pointer,
               "must be a number or a string such as \"sqrt(3)/2\" or \"cos(60deg)\", got " +
                   type_phrase(v));
    return std::nullopt;
}

/// A JSON array of at most kMaxShape elements; reports and returns nullptr otherwise.
const json* bounded_array(const json& v, const std::string& pointer, const std::string& what,
                          Errors& errors) {
    if (!v.is_array()) {
        errors.add(pointer, "must be " + what + ", got " + type_phrase(v));
        return nullptr;
    }
    if (v.size() > kMaxShape) {
        errors.add(pointer, "has " + std::to_string(v.size()) + " elements, more than " +
                                std::to_string(kMaxShape) + " (" + what + " is asked)");
        return nullptr;
    }
    return &v;
}

core::CreditRules to_rules(const CreditOptions& c) {
    core::CreditRules r;
    r.policy = c.policy == "all_or_nothing" ? core::CreditPolicy::kAllOrNothing
               : c.policy == "per_mistake"  ? core::CreditPolicy::kPerMistake
                                            : core::CreditPolicy::kPerEntry;
    for (const auto& [k, v] : c.deductions) r.deductions.emplace(k, v);
    return r;
}

class CheckTask final : public Task {
  public:
    CheckTask(core::TransformProblem problem, core::StudentAnswer answer, double tolerance,
              Lang lang, core::CreditRules rules, ShapeNotes shape)
        : problem_(std::move(problem)),
          answer_(answer),
          tolerance_(tolerance),
          lang_(lang),
          rules_(std::move(rules)),
          shape_(std::move(shape)) {}

    std::expected<Output, Problem> run(core::RunControl& control) const override {
        if (control.canceled()) return std::unexpected(canceled_problem());
        const core::Solution solution = core::solve(problem_);
        const core::NumericAnswer reference{solution.matrix, solution.point};
        const core::CheckResult r = core::check_answer(problem_, reference, answer_, tolerance_);
        const core::Credit credit =
            core::grade(problem_, reference, answer_, r, tolerance_, rules_);
        const CheckContext ctx{problem_, solution, r, tolerance_, shape_};
        // Keys in sorted order (see json_writer.h).
        JsonWriter w;
        w.begin_object();
        w.key("correct").value(r.correct);
        w.key("credit").begin_object();
        w.key("entries_right").value(static_cast<double>(credit.entries_right));
        w.key("entries_total").value(static_cast<double>(credit.entries_total));
        w.key("lost").begin_array();
        for (const auto& loss : credit.lost) {
            w.begin_object();
            w.key("code").value(loss_code(loss));
            w.key("message").value(loss_message(lang_, ctx, credit, loss));
            w.key("pointers").begin_array();
            if (loss.kind == core::LossKind::kPart) {
                w.value(*loss.part == core::Part::kMatrixMissing ||
                                *loss.part == core::Part::kMatrixShape
                            ? "/answer/matrix"
                            : "/answer/point");
            } else {
                for (int i : loss.entries) w.value(entry_pointer(i));
            }
            w.end_array();
            w.key("points").value(loss.points);
            w.end_object();
        }
        w.end_array();
        w.key("policy").value(rules_.policy == core::CreditPolicy::kAllOrNothing ? "all_or_nothing"
                              : rules_.policy == core::CreditPolicy::kPerMistake ? "per_mistake"
                                                                                 : "per_entry");
        w.end_object();
        // The mistakes recognized, then the parts missing or malformed: the same {code, message}.
        const auto diagnosis = [&w](std::string_view code, std::string_view message) {
            w.begin_object().key("code").value(code).key("message").value(message).end_object();
        };
        w.key("diagnosis").begin_array();
        for (auto m : r.diagnosis) diagnosis(core::mistake_code(m), mistake_message(lang_, ctx, m));
        for (auto p : r.parts) diagnosis(core::part_code(p), part_message(lang_, ctx, p));
        w.end_array();
        w.key("entries_wrong").begin_array();
        for (const auto& e : r.wrong) {
            w.begin_object().key("expected").value(e.expected == 0.0 ? 0.0 : e.expected);
            w.key("expected_exact");
            const bool exact = e.index < 16 ? solution.exact.has_value()
                                            : solution.point_exact.has_value();
            if (exact)
                w.value(right_value_text(solution, e.index));
            else
                w.null();
            w.key("got")
                .value(e.got == 0.0 ? 0.0 : e.got)
                .key("pointer")
                .value(entry_pointer(e.index))
                .end_object();
        }
        w.end_array();
        w.key("expected");
        write_solution(w, problem_, solution);
        w.key("lang").value(lang_ == Lang::kRu ? "ru" : "en");
        w.key("max_abs_error").value(r.max_abs_error);
        w.key("score").value(credit.score);
        w.end_object();
        control.set_progress(1.0);
        return Output{JsonText{std::move(w).take()}};
    }

  private:
    core::TransformProblem problem_;
    core::StudentAnswer answer_;
    double tolerance_;
    Lang lang_;
    core::CreditRules rules_;
    ShapeNotes shape_;
};

/// "3 rows of 3 entries", "4 rows of 4, 3, 4, 4 entries" (and the Russian).
void describe_matrix_shape(const std::vector<std::size_t>& rows, ShapeNotes& out) {
    const bool same = std::all_of(rows.begin(), rows.end(), [&](std::size_t n) { return n == rows[0]; });
    std::string sizes;
    if (!rows.empty() && same) {
        sizes = std::to_string(rows[0]);
    } else {
        for (std::size_t i = 0; i < rows.size(); ++i)
            sizes += (i ? ", " : "") + std::to_string(rows[i]);
    }
    const std::string n = std::to_string(rows.size());
    out.matrix = rows.empty() ? "no rows" : n + " rows of " + sizes + " entries";
    out.matrix_ru = rows.empty() ? "нет строк" : "строк: " + n + ", элементов в строке: " + sizes;
}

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
    const auto lang = r.one_of("lang", {"en", "ru"}, "en");
    std::optional<CreditOptions> credit = CreditOptions{};
    if (const json* c = r.find("credit")) credit = read_credit(*c, "/credit", errors);

    core::StudentAnswer answer;
    ShapeNotes shape;
    if (const json* a = r.require("answer")) {
        ObjectReader ar(*a, "/answer", errors);
        if (const json* m = ar.find("matrix")) {
            if (const json* rows = bounded_array(*m, "/answer/matrix", "4 rows of 4 entries", errors)) {
                std::array<double, 16> values{};
                std::vector<std::size_t> sizes;
                bool ok = true;
                for (std::size_t i = 0; i < rows->size(); ++i) {
                    const std::string rp = pointer_join("/answer/matrix", i);
                    const json* row = bounded_array((*rows)[i], rp, "a row of 4 entries", errors);
                    if (!row) {
                        ok = false;
                        continue;
                    }
                    sizes.push_back(row->size());
                    for (std::size_t j = 0; j < row->size(); ++j) {
                        auto v = read_entry((*row)[j], pointer_join(rp, j), errors);
                        if (!v)
                            ok = false;
                        else if (i < 4 && j < 4)
                            values[i * 4 + j] = *v;
                    }
                }
                const bool square4 = sizes.size() == 4 &&
                                     std::all_of(sizes.begin(), sizes.end(),
                                                 [](std::size_t n) { return n == 4; });
                if (ok && square4) {
                    answer.matrix = values;
                } else if (ok) {
                    answer.matrix_shape_wrong = true;
                    describe_matrix_shape(sizes, shape);
                }
            }
        }
        if (const json* pt = ar.find("point")) {
            if (const json* arr = bounded_array(*pt, "/answer/point", "[x, y, z]", errors)) {
                glm::dvec3 v(0.0);
                bool ok = true;
                for (std::size_t i = 0; i < arr->size(); ++i) {
                    auto e = read_entry((*arr)[i], pointer_join("/answer/point", i), errors);
                    if (!e)
                        ok = false;
                    else if (i < 3)
                        v[static_cast<glm::length_t>(i)] = *e;
                }
                if (ok && arr->size() == 3) {
                    answer.point = v;
                } else if (ok) {
                    answer.point_shape_wrong = true;
                    shape.point_size = arr->size();
                }
            }
            if (problem && !problem->point)
                errors.add("/answer/point",
                           "the problem has no point to transform (give problem.point)");
        }
        ar.finish();
    }
    r.finish();
    if (!errors.empty() || !problem || !tolerance || !lang || !credit)
        return std::unexpected(errors.problem());
    return std::make_unique<CheckTask>(std::move(*problem), answer, *tolerance,
                                       *lang == "ru" ? Lang::kRu : Lang::kEn, to_rules(*credit),
                                       std::move(shape));
}

}  // namespace shadelab::api
