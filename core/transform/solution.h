#pragma once
/// \file
/// The answer to a transform problem with every step: each elementary step's matrix, their
/// product, the image of the point, in double and (where it exists) exactly.
///
/// Teaching note. The steps are listed in the order they act on the point: a rotation about an
/// axis through c becomes T(−c), R, T(c). In the column convention the composite is the product
/// with the last step leftmost (M = S_n·…·S_1, p' = M·p); in the row convention every matrix is
/// the transpose and the first step is leftmost (M = S_1ᵀ·…·S_nᵀ, p' = p·M), which is the
/// transpose of the column composite, so both give the same point.

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <vector>

#include "core/transform/exact_matrix.h"
#include "core/transform/transform_step.h"

namespace shadelab::core {

/// A problem: a list of steps acting in order, an optional point, and the conventions.
struct TransformProblem {
    std::vector<TransformStep> steps;
    std::optional<glm::dvec3> point;
    Convention convention = Convention::kColumn;
    Handedness handedness = Handedness::kRight;
};

/// One elementary step of the answer, its matrix in the problem's convention.
struct SolvedStep {
    TransformStep step;                ///< elementary: a Rotate here never has `through`
    glm::dmat4 matrix;                 ///< in the problem's convention
    std::optional<ExactMatrix> exact;  ///< in the problem's convention; none if not in Q(√2,√3)
};

/// The full answer.
struct Solution {
    std::vector<SolvedStep> steps;     ///< in the order they act
    glm::dmat4 matrix;                 ///< the composite, in the problem's convention
    std::optional<ExactMatrix> exact;  ///< the composite exactly, same convention
    glm::dmat4 column_composite;       ///< the composite in column form, whatever the convention
    std::optional<glm::dvec3> point;   ///< the image of the problem's point, if it has one
    std::optional<ExactVec3> point_exact;
};

/// Solves `problem`: numbers always, exact forms where they exist. Precondition: every
/// arbitrary axis is non-zero (the api validates).
Solution solve(const TransformProblem& problem);

/// Only the numbers (no exact forms, no steps): the composite in the problem's convention and the
/// point. What the checker recomputes under each mistake.
struct NumericAnswer {
    glm::dmat4 matrix;
    std::optional<glm::dvec3> point;
};
NumericAnswer solve_numeric(const TransformProblem& problem);

}  // namespace shadelab::core
