// The cost of /v1/transform and /v1/check in core and api: the lecture's problems with exact
// forms. Run: build/release/bench/bench --benchmark_filter=Transform --benchmark_repetitions=10
#include <benchmark/benchmark.h>

#include <numbers>

#include "api/prepare_by_kind.h"
#include "api/transform/problem_json.h"
#include "core/transform/check.h"
#include "core/transform/solution.h"

namespace {

using namespace shadelab;

constexpr double kDeg = std::numbers::pi / 180.0;

core::TransformProblem lecture(int which) {
    core::TransformProblem p;
    p.point = glm::dvec3(10, 0, 10);
    switch (which) {
        case 1:
            p.steps = {core::rotate_about(core::AxisKind::kX, 60 * kDeg)};
            break;
        case 2:
            p.steps = {core::rotate_about(core::AxisKind::kX, 60 * kDeg, glm::dvec3(5, 5, 5))};
            break;
        default:
            p.steps = {core::rotate_about(glm::dvec3(0, 3, 4), 60 * kDeg)};
            break;
    }
    return p;
}

/// The body of POST /v1/transform for lecture 1.2.
nlohmann::json lecture12_body() {
    return nlohmann::json::parse(
        R"({"point": [10, 0, 10], "rotation": {"axis": "x", "angle_deg": 60, "through": [5, 5, 5]}})");
}

/// core::solve with exact forms: lecture 1.1, 1.2 (three steps), 1.3 (arbitrary axis).
void BM_TransformSolveLecture(benchmark::State& state) {
    const core::TransformProblem p = lecture(static_cast<int>(state.range(0)));
    for (auto _ : state) {
        core::Solution s = core::solve(p);
        benchmark::DoNotOptimize(s);
    }
}
BENCHMARK(BM_TransformSolveLecture)->Arg(1)->Arg(2)->Arg(3);

/// The whole api path of POST /v1/transform for lecture 1.2: validate, solve, write the JSON
/// text (exact strings and LaTeX included). HTTP parsing is not in it.
void BM_TransformRequestLecture12(benchmark::State& state) {
    const nlohmann::json body = lecture12_body();
    const api::Limits limits;
    for (auto _ : state) {
        auto task = api::prepare_transform(body, limits);
        core::RunControl control;
        auto out = (*task)->run(control);
        std::string text = api::output_text(*out);
        benchmark::DoNotOptimize(text);
    }
}
BENCHMARK(BM_TransformRequestLecture12);

/// core::check_answer of a transposed answer to lecture 1.2 (every mistake recomputed).
void BM_TransformCheckLecture12(benchmark::State& state) {
    const core::TransformProblem p = lecture(2);
    const core::NumericAnswer ref = core::solve_numeric(p);
    core::StudentAnswer a;
    std::array<double, 16> m{};
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            m[static_cast<std::size_t>(r * 4 + c)] = core::entry(ref.matrix, c, r);
    a.matrix = m;
    for (auto _ : state) {
        auto r = core::check_answer(p, ref, a, 1e-3);
        benchmark::DoNotOptimize(r);
    }
}
BENCHMARK(BM_TransformCheckLecture12);

}  // namespace

namespace {

/// Writing the answer to lecture 1.2 without solving it (exact strings, LaTeX, labels, text).
void BM_TransformAnswerWriteLecture12(benchmark::State& state) {
    const core::TransformProblem p = lecture(2);
    const core::Solution s = core::solve(p);
    for (auto _ : state) {
        api::JsonWriter w;
        api::write_solution(w, p, s);
        benchmark::DoNotOptimize(w.text());
    }
}
BENCHMARK(BM_TransformAnswerWriteLecture12);

/// Validation alone (the part the I/O thread runs before queueing).
void BM_TransformPrepareLecture12(benchmark::State& state) {
    const nlohmann::json body = lecture12_body();
    const api::Limits limits;
    for (auto _ : state) {
        auto task = api::prepare_transform(body, limits);
        benchmark::DoNotOptimize(task);
    }
}
BENCHMARK(BM_TransformPrepareLecture12);

}  // namespace
