#pragma once
/// \file
/// Exact 4x4 matrices over Q(√2, √3) for the transform steps of transform_step.h, when they
/// exist: rotations by multiples of 15° about x, y, z or about an axis whose squared length is a
/// rational square times 1, 2, 3 or 6, translations and scales by decimals (0.1 is read as 1/10,
/// as written in JSON). Everything else (an angle of 10°, an axis (1, 2, 3) whose length needs
/// √14, an overflow of the 64-bit rationals) has no exact form: nullopt.

#include <array>
#include <glm/vec3.hpp>
#include <optional>
#include <span>

#include "core/transform/exact_number.h"
#include "core/transform/transform_step.h"

namespace shadelab::core {

/// Row-major 4x4: element (row, col) at [row * 4 + col].
using ExactMatrix = std::array<Surd, 16>;
using ExactVec3 = std::array<Surd, 3>;

/// The identity.
ExactMatrix exact_identity();
/// a·b; nullopt on overflow.
std::optional<ExactMatrix> exact_multiply(const ExactMatrix& a, const ExactMatrix& b);
ExactMatrix exact_transpose(const ExactMatrix& m);
/// The column-form matrix of one step (a rotation through a point is T(c)·R·T(−c)), or nullopt
/// when it has no exact form.
std::optional<ExactMatrix> exact_step_matrix(const TransformStep& step,
                                             Handedness handedness = Handedness::kRight);
/// The exact coordinates of a point given in double (each read as its shortest decimal).
std::optional<ExactVec3> exact_point(glm::dvec3 p);
/// M·(p, 1) for a column-form affine M; nullopt on overflow.
std::optional<ExactVec3> exact_transform_point(const ExactMatrix& m_column, const ExactVec3& p);

}  // namespace shadelab::core
