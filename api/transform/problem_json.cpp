#include "api/transform/problem_json.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <glm/gtc/type_ptr.hpp>
#include <numbers>

#include "api/transform/transform_json.h"

namespace shadelab::api {

namespace {

/// -0 becomes 0 so that answers never show "-0.0".
double clean(double x) { return x == 0.0 ? 0.0 : x; }

void write_rows(JsonWriter& w, const glm::dmat4& m) {
    w.begin_array();
    for (int r = 0; r < 4; ++r) {
        w.begin_array();
        for (int c = 0; c < 4; ++c) w.value(clean(core::entry(m, r, c)));
        w.end_array();
    }
    w.end_array();
}

void write_exact_rows(JsonWriter& w, const std::optional<core::ExactMatrix>& m) {
    if (!m) {
        w.null();
        return;
    }
    std::string text;  // one buffer for the 16 entries
    w.begin_array();
    for (std::size_t r = 0; r < 4; ++r) {
        w.begin_array();
        for (std::size_t c = 0; c < 4; ++c) {
            text.clear();
            core::append_python(text, (*m)[r * 4 + c]);
            w.value(text);
        }
        w.end_array();
    }
    w.end_array();
}

/// A pmatrix of the exact entries, or of the numbers (10 significant digits) when there are none.
std::string latex_matrix(const glm::dmat4& m, const std::optional<core::ExactMatrix>& exact) {
    std::string s = "\\begin{pmatrix}";
    s.reserve(512);
    for (int r = 0; r < 4; ++r) {
        if (r > 0) s += " \\\\ ";
        for (int c = 0; c < 4; ++c) {
            if (c > 0) s += " & ";
            if (exact) {
                core::append_latex(s, (*exact)[static_cast<std::size_t>(r * 4 + c)]);
            } else {
                char buf[32];
                std::snprintf(buf, sizeof buf, "%.10g", clean(core::entry(m, r, c)));
                s += buf;
            }
        }
    }
    return s + "\\end{pmatrix}";
}

std::string vec_text(glm::dvec3 v) {
    return format_number(v.x) + "," + format_number(v.y) + "," + format_number(v.z);
}

// Keys in sorted order: the text is what nlohmann's dump() of the same object writes.
void write_step(JsonWriter& w, const core::SolvedStep& s) {
    w.begin_object();
    w.key("exact");
    write_exact_rows(w, s.exact);
    w.key("label").value(step_label(s.step));
    w.key("latex").value(latex_matrix(s.matrix, s.exact));
    w.key("matrix");
    write_rows(w, s.matrix);
    w.end_object();
}

}  // namespace

std::string format_number(double x) {
    char buf[64];
    const auto res = std::to_chars(buf, buf + sizeof buf, clean(x));
    return std::string(buf, res.ptr);
}

std::string format_degrees(double angle_rad) {
    if (auto k = core::multiple_of_15_deg(angle_rad)) return std::to_string(*k * 15);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.12g", angle_rad * 180.0 / std::numbers::pi);
    return buf;
}

std::string step_label(const core::TransformStep& step) {
    if (const auto* t = std::get_if<core::Translate>(&step))
        return "T(" + vec_text(t->offset) + ")";
    if (const auto* s = std::get_if<core::Scale>(&step)) return "S(" + vec_text(s->factors) + ")";
    const auto& r = std::get<core::Rotate>(step);
    std::string axis;
    switch (r.axis) {
        case core::AxisKind::kX:
            axis = "x";
            break;
        case core::AxisKind::kY:
            axis = "y";
            break;
        case core::AxisKind::kZ:
            axis = "z";
            break;
        case core::AxisKind::kArbitrary:
            axis = "(" + vec_text(r.direction) + ")";
            break;
    }
    std::string label = "R_" + axis + "(" + format_degrees(r.angle_rad) + ")";
    if (r.through) label += " through (" + vec_text(*r.through) + ")";
    return label;
}

std::optional<core::TransformProblem> read_transform_problem(
    const json& value, const std::string& pointer, Errors& errors,
    const core::TransformProblem& defaults) {
    ObjectReader r(value, pointer, errors);
    if (!r.valid()) return std::nullopt;
    bool ok = true;
    core::TransformProblem p;
    p.convention = defaults.convention;
    p.handedness = defaults.handedness;

    if (r.has("point")) {
        p.point = r.vec3("point");
        if (!p.point) ok = false;
    } else {
        r.find("point");
    }
    const auto convention = r.one_of("convention", {"column", "row"},
                                     p.convention == core::Convention::kRow ? "row" : "column");
    const auto handedness = r.one_of("handedness", {"right", "left"},
                                     p.handedness == core::Handedness::kLeft ? "left" : "right");
    if (!convention || !handedness)
        ok = false;
    else {
        p.convention = *convention == "row" ? core::Convention::kRow : core::Convention::kColumn;
        p.handedness = *handedness == "left" ? core::Handedness::kLeft : core::Handedness::kRight;
    }

    // Exactly one of `rotation` and `transforms`.
    const json* rotation = r.find("rotation");
    const json* transforms = r.find("transforms");
    if (r.find("problems")) {
        errors.add(r.ptr("problems"), "batches do not nest: a problem of a batch is one problem");
        ok = false;
    }
    if (rotation && transforms) {
        errors.add(r.ptr("transforms"), "give either rotation or transforms, not both");
        ok = false;
    } else if (rotation) {
        auto rot = read_rotation(*rotation, r.ptr("rotation"), errors);
        if (rot)
            p.steps = {*rot};
        else
            ok = false;
    } else if (transforms) {
        auto steps = read_transform_list(*transforms, r.ptr("transforms"), errors);
        if (steps)
            p.steps = std::move(*steps);
        else
            ok = false;
    } else if (r.valid()) {
        errors.add(r.ptr("rotation"), "is required (or give transforms, a list of steps)");
        ok = false;
    }
    r.finish();
    // Unknown keys were reported by finish(); they make the problem invalid too.
    for (auto it = value.begin(); it != value.end(); ++it) {
        const auto& k = it.key();
        if (k != "point" && k != "rotation" && k != "transforms" && k != "convention" &&
            k != "handedness" && k != "problems")
            ok = false;
    }
    if (!ok) return std::nullopt;
    return p;
}

void write_solution(JsonWriter& w, const core::TransformProblem& problem,
                    const core::Solution& s) {
    // Keys in sorted order (see json_writer.h).
    w.begin_object();
    w.key("column_major").begin_array();
    const double* v = glm::value_ptr(s.column_composite);
    for (int i = 0; i < 16; ++i) w.value(clean(v[i]));
    w.end_array();
    w.key("convention").value(problem.convention == core::Convention::kRow ? "row" : "column");
    w.key("exact");
    write_exact_rows(w, s.exact);
    w.key("handedness").value(problem.handedness == core::Handedness::kLeft ? "left" : "right");
    w.key("latex").value(latex_matrix(s.matrix, s.exact));
    w.key("matrix");
    write_rows(w, s.matrix);
    w.key("point");
    if (s.point)
        w.begin_array()
            .value(clean(s.point->x))
            .value(clean(s.point->y))
            .value(clean(s.point->z))
            .end_array();
    else
        w.null();
    w.key("point_exact");
    if (s.point_exact) {
        w.begin_array();
        std::string text;
        for (const auto& e : *s.point_exact) {
            text.clear();
            core::append_python(text, e);
            w.value(text);
        }
        w.end_array();
    } else {
        w.null();
    }
    w.key("steps").begin_array();
    for (const auto& st : s.steps) write_step(w, st);
    w.end_array();
    w.end_object();
}

}  // namespace shadelab::api
