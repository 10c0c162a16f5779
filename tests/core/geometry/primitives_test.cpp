// Tessellation: counts known before tessellating, outward counter-clockwise faces, unit
// outward vertex normals; OBJ reading; mesh helpers.
#include "core/geometry/primitives.h"

#include <cmath>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "core/geometry/mesh.h"
#include "core/geometry/obj.h"

namespace shadelab::core {
namespace {

glm::dvec3 centroid(const Mesh& m, std::size_t f) {
    glm::dvec3 c(0.0);
    for (auto i : m.face(f)) c += m.positions[i];
    return c / static_cast<double>(m.face(f).size());
}

/// Every face's Newell normal points away from `inside(centroid)`, the nearest point of the
/// solid's core (its centre, axis or core circle), and so do the vertex normals.
template <class Inside>
void expect_outward(const Mesh& m, Inside inside) {
    ASSERT_EQ(m.normals.size(), m.positions.size());
    for (std::size_t f = 0; f < m.face_count(); ++f) {
        const glm::dvec3 c = centroid(m, f);
        const glm::dvec3 n = newell_normal(m, m.positions, f);
        EXPECT_GT(glm::dot(n, c - inside(c)), 0.0) << "face " << f;
    }
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
        EXPECT_NEAR(glm::length(m.normals[v]), 1.0, 1e-12);
        EXPECT_GE(glm::dot(m.normals[v], m.positions[v] - inside(m.positions[v])), 0.0);
    }
}

void expect_counts(const Mesh& m, MeshCounts c) {
    EXPECT_EQ(static_cast<std::int64_t>(m.positions.size()), c.vertices);
    EXPECT_EQ(static_cast<std::int64_t>(m.face_count()), c.faces);
}

TEST(Primitives, SphereIsOutwardAndCountsMatch) {
    for (int segments : {3, 4, 7, 16, 33}) {
        const glm::dvec3 c(1, -2, 3);
        const Mesh m = sphere_mesh(c, 2.0, segments);
        expect_counts(m, sphere_counts(segments));
        expect_outward(m, [&](glm::dvec3) { return c; });
        for (const auto& p : m.positions) EXPECT_NEAR(glm::length(p - c), 2.0, 1e-12);
    }
    EXPECT_EQ(sphere_counts(32).faces, 32 * 16);
}

TEST(Primitives, BoxIsOutwardAndSized) {
    const glm::dvec3 c(0.5, 0, -1);
    const Mesh m = box_mesh(c, {1, 2, 3});
    expect_counts(m, box_counts());
    expect_outward(m, [&](glm::dvec3) { return c; });
    for (const auto& p : m.positions) {
        EXPECT_DOUBLE_EQ(std::abs(p.x - c.x), 0.5);
        EXPECT_DOUBLE_EQ(std::abs(p.y - c.y), 1.0);
        EXPECT_DOUBLE_EQ(std::abs(p.z - c.z), 1.5);
    }
}

TEST(Primitives, CylinderIsOutward) {
    const glm::dvec3 c(0, 1, 0);
    const Mesh m = cylinder_mesh(c, 0.5, 2.0, 12);
    expect_counts(m, cylinder_counts(12));
    // Side faces point away from the axis, caps away from the centre plane.
    for (std::size_t f = 0; f < m.face_count(); ++f) {
        const glm::dvec3 q = centroid(m, f);
        const glm::dvec3 n = newell_normal(m, m.positions, f);
        const bool cap = std::abs(std::abs(q.y - c.y) - 1.0) < 1e-12;
        const glm::dvec3 away = cap ? glm::dvec3(0, q.y - c.y, 0) : glm::dvec3(q.x, 0, q.z);
        EXPECT_GT(glm::dot(n, away), 0.0) << f;
    }
}

TEST(Primitives, TorusIsOutward) {
    const Mesh m = torus_mesh({0, 0, 0}, 1.0, 0.3, 24, 12);
    expect_counts(m, torus_counts(24, 12));
    expect_outward(m, [](glm::dvec3 p) {
        const glm::dvec3 d = glm::normalize(glm::dvec3(p.x, 0, p.z));
        return d;  // nearest point of the core circle
    });
}

TEST(Primitives, PlaneFacesUp) {
    const Mesh m = plane_mesh({0, -1, 0}, 4, 2);
    expect_counts(m, plane_counts());
    const glm::dvec3 n = newell_normal(m, m.positions, 0);
    EXPECT_GT(n.y, 0.0);
    EXPECT_DOUBLE_EQ(n.y, 2.0 * 8.0);  // twice the area
}

TEST(Mesh, NewellNormalOfDegenerateFaceIsZero) {
    const std::vector<glm::dvec3> collinear = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
    EXPECT_EQ(newell_normal(collinear), glm::dvec3(0.0));
    const std::vector<glm::dvec3> quad = {{0, 0, 0}, {2, 0, 0}, {2, 3, 0}, {0, 3, 0}};
    EXPECT_EQ(newell_normal(quad), glm::dvec3(0, 0, 12));
}

TEST(Obj, ReadsPolygonsNormalsAndNegativeIndices) {
    const char* text =
        "# a quad and a triangle\n"
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
        "vt 0 0\nvn 0 0 1\nvn 0 0 -1\n"
        "f 1//1 2//1 3//1 4//1\n"
        "f -4/1/2 -2/1/2 -3/1/2\n"
        "g ignored\ns off\nf 1 2 3\n";
    auto m = parse_obj(text, 1e9);
    ASSERT_TRUE(m.has_value()) << m.error().message;
    ASSERT_EQ(m->face_count(), 3u);
    EXPECT_EQ(m->face(0).size(), 4u);
    // (v, vn) pairs: 4 with vn1, 3 with vn2, 3 without a normal.
    EXPECT_EQ(m->positions.size(), 10u);
    ASSERT_EQ(m->normals.size(), m->positions.size());
    EXPECT_EQ(m->normals[m->face(0)[0]], glm::dvec3(0, 0, 1));
    EXPECT_EQ(m->normals[m->face(1)[0]], glm::dvec3(0, 0, -1));
    EXPECT_EQ(m->positions[m->face(1)[1]], glm::dvec3(1, 1, 0));  // -2 -> vertex 3
    EXPECT_EQ(m->normals[m->face(2)[0]], glm::dvec3(0.0));         // none given
}

TEST(Obj, CountsBeforeParsing) {
    const ObjCounts c = obj_counts("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n  f  1 2 3 1\n");
    EXPECT_EQ(c.positions, 3);
    EXPECT_EQ(c.faces, 2);
    EXPECT_EQ(c.corners, 7);
}

TEST(Obj, ReportsTheBadLine) {
    struct Case {
        const char* text;
        int line;
    };
    const Case cases[] = {
        {"v 0 0 0\nv 1 0 0\nf 1 2 3\n", 3},            // index out of range
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4},   // 0 is not an OBJ index
        {"v 0 0 x\n", 1},                              // not a number
        {"v 0 0 0\nv 1 0 0\nf 1 2\n", 3},              // fewer than 3 corners
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nf 1//1 2//1 3//1\n", 5},  // zero normal
        {"v 0 0 1e300\n", 1},                          // out of range
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//2 2//1 3//1\n", 4},  // no normals at all
    };
    for (const Case& c : cases) {
        auto m = parse_obj(c.text, 1e9);
        ASSERT_FALSE(m.has_value()) << c.text;
        EXPECT_EQ(m.error().line, c.line) << c.text << ": " << m.error().message;
    }
}

}  // namespace
}  // namespace shadelab::core
