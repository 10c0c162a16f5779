#pragma once
/// \file
/// Elementary 4x4 homogeneous transforms (translate, scale, rotate about x/y/z, about an arbitrary
/// axis, about an axis through a point) as value types, and their composition.
///
/// Teaching note. A homogeneous 4x4 matrix acts on a point p = (x, y, z, 1). In the *column*
/// convention (GLM, OpenGL) p' = M·p and the translation sits in the last column; in the *row*
/// convention of many textbooks p' = p·M and the matrix is the transpose. The functions here build
/// the column form; `to_convention` transposes for the row form. A rotation by angle θ about a unit
/// axis u is Rodrigues' formula R = cosθ·I + sinθ·[u]× + (1 − cosθ)·u·uᵀ; for u = x, y, z it
/// reduces to the textbook R_x, R_y, R_z. Positive angles turn counter-clockwise seen from the
/// axis' positive end toward the origin (right-handed); a left-handed reading is the rotation by
/// −θ. Rotating about an axis through a point c moves c to the origin, rotates, and moves back:
/// T(c)·R·T(−c) in column form. A list of steps acts in list order, the first step first, so its
/// column-form product is M = S_n·…·S_2·S_1 (Foley, van Dam et al., "Computer Graphics", 5.2–5.7).
///
/// Angles are radians here; degrees are converted at the api edge only.

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <span>
#include <variant>
#include <vector>

namespace shadelab::core {

/// How p' is obtained from p: column vectors (p' = M·p, default, as GLM) or rows (p' = p·M).
enum class Convention { kColumn, kRow };

/// Right-handed (default; positive angles counter-clockwise seen from the axis' positive end) or
/// left-handed (the matrix of the rotation by −angle).
enum class Handedness { kRight, kLeft };

/// Moves every point by `offset` (world units).
struct Translate {
    glm::dvec3 offset{0.0};
    friend bool operator==(const Translate&, const Translate&) = default;
};

/// Scales about the origin by `factors` per axis (a uniform scale has three equal factors).
struct Scale {
    glm::dvec3 factors{1.0};
    friend bool operator==(const Scale&, const Scale&) = default;
};

/// Which axis a rotation turns about.
enum class AxisKind { kX, kY, kZ, kArbitrary };

/// A rotation by `angle_rad` about an axis, optionally through the point `through`.
/// For kArbitrary, `direction` is the axis as given (any non-zero length; it is normalized when the
/// matrix is built — keeping the raw vector lets exact forms and the checker's "axis not
/// normalized" diagnosis see it). For kX/kY/kZ, `direction` is the unit axis.
struct Rotate {
    AxisKind axis = AxisKind::kX;
    glm::dvec3 direction{1.0, 0.0, 0.0};
    double angle_rad = 0.0;
    std::optional<glm::dvec3> through;  ///< none: the axis passes through the origin
    friend bool operator==(const Rotate&, const Rotate&) = default;
};

/// One step of a transform list.
using TransformStep = std::variant<Translate, Scale, Rotate>;

/// A rotation about the x, y or z axis (`axis` must not be kArbitrary).
Rotate rotate_about(AxisKind axis, double angle_rad, std::optional<glm::dvec3> through = {});
/// A rotation about an arbitrary axis `direction` (precondition: non-zero length).
Rotate rotate_about(glm::dvec3 direction, double angle_rad, std::optional<glm::dvec3> through = {});

// ---- Elementary matrices, column form ------------------------------------------------------

/// T(offset): identity with `offset` in the last column.
glm::dmat4 translate_matrix(glm::dvec3 offset);
/// S(factors): diagonal (sx, sy, sz, 1).
glm::dmat4 scale_matrix(glm::dvec3 factors);
/// R_x(θ) = [[1,0,0],[0,c,−s],[0,s,c]] (right-handed, θ in radians).
glm::dmat4 rotate_x_matrix(double angle_rad);
/// R_y(θ) = [[c,0,s],[0,1,0],[−s,0,c]].
glm::dmat4 rotate_y_matrix(double angle_rad);
/// R_z(θ) = [[c,−s,0],[s,c,0],[0,0,1]].
glm::dmat4 rotate_z_matrix(double angle_rad);
/// Rodrigues' rotation about `axis` through the origin. The axis is normalized first
/// (precondition: non-zero length; a zero axis is rejected by the api before it gets here).
glm::dmat4 rotate_axis_matrix(glm::dvec3 axis, double angle_rad);
/// Rodrigues' formula with the axis used as given, *not* normalized: cosθ·I + sinθ·[u]× +
/// (1 − cosθ)·u·uᵀ. Not a rotation unless |u| = 1; it is the classic student mistake the checker
/// recognises.
glm::dmat4 rodrigues_raw_matrix(glm::dvec3 u, double angle_rad);

/// sin and cos of `angle_rad`, snapped to the exact values (0, ±1/2, ±√2/2, ...) rounded to double
/// when the angle is within 1e-12 (relative) of a multiple of 15° — degrees converted to radians
/// are never exact in double, and this way R_x(90°) has a 0, not 6e-17, where the cosine goes.
struct SinCos {
    double sin;
    double cos;
};
SinCos sin_cos(double angle_rad);

/// The multiple k of 15° that `angle_rad` is (within 1e-12 relative), or none.
std::optional<long long> multiple_of_15_deg(double angle_rad);

// ---- Steps and lists -----------------------------------------------------------------------

/// The elementary steps a step acts as, in the order they act: a rotation through a point c
/// expands to T(−c), R, T(c); every other step is itself (a Rotate without `through`).
std::vector<TransformStep> expand(const TransformStep& step);
/// expand() of every step of a list, concatenated in order.
std::vector<TransformStep> expand(std::span<const TransformStep> steps);

/// The column-form matrix of one step (a rotation through a point is the composite
/// T(c)·R·T(−c)); left-handed rotations turn by −angle.
glm::dmat4 step_matrix(const TransformStep& step, Handedness handedness = Handedness::kRight);

/// The column-form composite of a list acting in list order: S_n·…·S_1 (the identity when
/// empty). This is `world_from_model` for an object's `transform`.
glm::dmat4 compose(std::span<const TransformStep> steps,
                   Handedness handedness = Handedness::kRight);

/// The matrix in `convention`: column as is, row the transpose.
glm::dmat4 to_convention(const glm::dmat4& m_column, Convention convention);

/// p' = M·(p, 1) for a column-form affine M (the w row is (0,0,0,1) for every step here).
glm::dvec3 transform_point(const glm::dmat4& m_column, glm::dvec3 p);

/// The matrix entry at row `row`, column `col` (GLM stores columns: m[col][row]).
inline double entry(const glm::dmat4& m, int row, int col) { return m[col][row]; }

}  // namespace shadelab::core
