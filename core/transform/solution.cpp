#include "core/transform/solution.h"

namespace shadelab::core {

Solution solve(const TransformProblem& problem) {
    Solution out;
    const bool row = problem.convention == Convention::kRow;
    const std::vector<TransformStep> elementary = expand(problem.steps);
    out.steps.reserve(elementary.size());

    // Multiply in column form, last step leftmost; transpose at the end for the row form.
    glm::dmat4 column(1.0);
    std::optional<ExactMatrix> exact_column = exact_identity();
    for (const auto& step : elementary) {
        const glm::dmat4 m = step_matrix(step, problem.handedness);
        column = m * column;
        auto e = exact_step_matrix(step, problem.handedness);
        if (exact_column) exact_column = e ? exact_multiply(*e, *exact_column) : std::nullopt;
        if (e && row) e = exact_transpose(*e);
        out.steps.push_back({step, to_convention(m, problem.convention), std::move(e)});
    }
    out.column_composite = column;
    out.matrix = to_convention(column, problem.convention);
    if (exact_column) out.exact = row ? exact_transpose(*exact_column) : *exact_column;

    // The point: p' = M·p in column form equals p·Mᵀ in row form.
    if (problem.point) {
        out.point = transform_point(column, *problem.point);
        if (exact_column) {
            if (auto p = exact_point(*problem.point))
                out.point_exact = exact_transform_point(*exact_column, *p);
        }
    }
    return out;
}

NumericAnswer solve_numeric(const TransformProblem& problem) {
    const glm::dmat4 column = compose(problem.steps, problem.handedness);
    NumericAnswer out{to_convention(column, problem.convention), std::nullopt};
    if (problem.point) out.point = transform_point(column, *problem.point);
    return out;
}

}  // namespace shadelab::core
