#include "core/transform/exact_matrix.h"

#include <cmath>

namespace shadelab::core {

namespace {

bool all_exact(const ExactMatrix& m) {
    for (const auto& e : m)
        if (!e.exact()) return false;
    return true;
}

std::optional<ExactMatrix> checked(const ExactMatrix& m) {
    if (!all_exact(m)) return std::nullopt;
    return m;
}

std::optional<ExactVec3> exact_vec(glm::dvec3 v) {
    ExactVec3 out{Surd(Rational::from_double(v.x)), Surd(Rational::from_double(v.y)),
                  Surd(Rational::from_double(v.z))};
    for (const auto& e : out)
        if (!e.exact()) return std::nullopt;
    return out;
}

std::optional<ExactMatrix> exact_translate(glm::dvec3 offset) {
    auto t = exact_vec(offset);
    if (!t) return std::nullopt;
    ExactMatrix m = exact_identity();
    m[3] = (*t)[0];
    m[7] = (*t)[1];
    m[11] = (*t)[2];
    return m;
}

/// Rodrigues' formula over the field, u a unit axis.
ExactMatrix exact_rodrigues(const ExactVec3& u, const Surd& s, const Surd& c) {
    const Surd t = Surd(1) - c;
    const Surd &x = u[0], &y = u[1], &z = u[2];
    ExactMatrix m = exact_identity();
    m[0] = c + t * x * x;
    m[1] = t * x * y - s * z;
    m[2] = t * x * z + s * y;
    m[4] = t * y * x + s * z;
    m[5] = c + t * y * y;
    m[6] = t * y * z - s * x;
    m[8] = t * z * x - s * y;
    m[9] = t * z * y + s * x;
    m[10] = c + t * z * z;
    return m;
}

std::optional<ExactMatrix> exact_rotation(const Rotate& r, Handedness handedness) {
    auto k = multiple_of_15_deg(r.angle_rad);
    if (!k) return std::nullopt;
    const long long k_signed = handedness == Handedness::kLeft ? -*k : *k;
    const Surd s = sin_15_multiple(k_signed), c = cos_15_multiple(k_signed);
    ExactVec3 u;
    switch (r.axis) {
        case AxisKind::kX:
            u = {Surd(1), Surd(0), Surd(0)};
            break;
        case AxisKind::kY:
            u = {Surd(0), Surd(1), Surd(0)};
            break;
        case AxisKind::kZ:
            u = {Surd(0), Surd(0), Surd(1)};
            break;
        case AxisKind::kArbitrary: {
            auto v = exact_vec(r.direction);
            if (!v) return std::nullopt;
            const Rational n2 = (*v)[0].coef(0) * (*v)[0].coef(0) +
                                (*v)[1].coef(0) * (*v)[1].coef(0) +
                                (*v)[2].coef(0) * (*v)[2].coef(0);
            auto inv = inverse_sqrt(n2);
            if (!inv) return std::nullopt;
            u = {(*v)[0] * *inv, (*v)[1] * *inv, (*v)[2] * *inv};
            break;
        }
    }
    return checked(exact_rodrigues(u, s, c));
}

}  // namespace

ExactMatrix exact_identity() {
    ExactMatrix m{};
    for (int i = 0; i < 4; ++i) m[static_cast<std::size_t>(i * 5)] = Surd(1);
    return m;
}

std::optional<ExactMatrix> exact_multiply(const ExactMatrix& a, const ExactMatrix& b) {
    ExactMatrix m{};
    for (std::size_t r = 0; r < 4; ++r)
        for (std::size_t c = 0; c < 4; ++c) {
            Surd sum;
            for (std::size_t k = 0; k < 4; ++k) {
                const Surd& x = a[r * 4 + k];
                const Surd& y = b[k * 4 + c];
                if (x.is_zero() || y.is_zero()) continue;  // most entries are 0: skip the work
                sum = sum + x * y;
            }
            m[r * 4 + c] = sum;
        }
    return checked(m);
}

ExactMatrix exact_transpose(const ExactMatrix& m) {
    ExactMatrix t{};
    for (std::size_t r = 0; r < 4; ++r)
        for (std::size_t c = 0; c < 4; ++c) t[c * 4 + r] = m[r * 4 + c];
    return t;
}

std::optional<ExactMatrix> exact_step_matrix(const TransformStep& step, Handedness handedness) {
    if (const auto* t = std::get_if<Translate>(&step)) return exact_translate(t->offset);
    if (const auto* s = std::get_if<Scale>(&step)) {
        auto f = exact_vec(s->factors);
        if (!f) return std::nullopt;
        ExactMatrix m = exact_identity();
        m[0] = (*f)[0];
        m[5] = (*f)[1];
        m[10] = (*f)[2];
        return m;
    }
    const auto& r = std::get<Rotate>(step);
    auto rot = exact_rotation(r, handedness);
    if (!rot || !r.through) return rot;
    auto to_origin = exact_translate(-*r.through);
    auto back = exact_translate(*r.through);
    if (!to_origin || !back) return std::nullopt;
    auto m = exact_multiply(*rot, *to_origin);
    if (!m) return std::nullopt;
    return exact_multiply(*back, *m);
}

std::optional<ExactVec3> exact_point(glm::dvec3 p) { return exact_vec(p); }

std::optional<ExactVec3> exact_transform_point(const ExactMatrix& m, const ExactVec3& p) {
    ExactVec3 out;
    for (std::size_t r = 0; r < 3; ++r)
        out[r] = m[r * 4 + 0] * p[0] + m[r * 4 + 1] * p[1] + m[r * 4 + 2] * p[2] + m[r * 4 + 3];
    for (const auto& e : out)
        if (!e.exact()) return std::nullopt;
    return out;
}

}  // namespace shadelab::core
