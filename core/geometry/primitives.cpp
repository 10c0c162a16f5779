#include "core/geometry/primitives.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace shadelab::core {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

int sphere_stacks(int segments) noexcept { return std::max(2, segments / 2); }

}  // namespace

MeshCounts sphere_counts(int segments) noexcept {
    const std::int64_t s = segments;
    const std::int64_t t = sphere_stacks(segments);
    return {2 + (t - 1) * s, t * s};
}

Mesh sphere_mesh(glm::dvec3 center, double radius, int segments) {
    const int stacks = sphere_stacks(segments);
    Mesh mesh;
    const MeshCounts counts = sphere_counts(segments);
    mesh.positions.reserve(static_cast<std::size_t>(counts.vertices));
    mesh.normals.reserve(static_cast<std::size_t>(counts.vertices));
    auto add_vertex = [&](glm::dvec3 n) {
        mesh.normals.push_back(n);
        mesh.positions.push_back(center + radius * n);
    };
    // p(theta, phi) = (sin theta sin phi, cos theta, sin theta cos phi): theta from the north pole
    // (+y), phi from +z towards +x. d/dtheta x d/dphi points outward.
    add_vertex({0.0, 1.0, 0.0});  // vertex 0: north pole
    for (int i = 1; i < stacks; ++i) {
        const double theta = std::numbers::pi * i / stacks;
        for (int j = 0; j < segments; ++j) {
            const double phi = kTwoPi * j / segments;
            add_vertex({std::sin(theta) * std::sin(phi), std::cos(theta),
                        std::sin(theta) * std::cos(phi)});
        }
    }
    add_vertex({0.0, -1.0, 0.0});  // last vertex: south pole
    const auto ring = [&](int i, int j) {  // vertex of stack ring i (1..stacks-1), slice j
        return static_cast<std::uint32_t>(1 + (i - 1) * segments + (j % segments));
    };
    const auto south = static_cast<std::uint32_t>(mesh.positions.size() - 1);
    for (int j = 0; j < segments; ++j) mesh.add_face({0, ring(1, j), ring(1, j + 1)});
    for (int i = 1; i + 1 < stacks; ++i)
        for (int j = 0; j < segments; ++j)
            mesh.add_face({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1), ring(i, j + 1)});
    for (int j = 0; j < segments; ++j)
        mesh.add_face({ring(stacks - 1, j), south, ring(stacks - 1, j + 1)});
    return mesh;
}

MeshCounts box_counts() noexcept { return {24, 6}; }

Mesh box_mesh(glm::dvec3 center, glm::dvec3 size) {
    Mesh mesh;
    const glm::dvec3 h = 0.5 * size;
    // For each face: outward normal n and in-plane axes u, v with u x v = n, so the corners
    // (-u,-v), (+u,-v), (+u,+v), (-u,+v) run counter-clockwise about n.
    struct Side {
        glm::dvec3 n, u, v;
    };
    static const Side kSides[] = {
        {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},  {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
        {{0, 1, 0}, {0, 0, 1}, {1, 0, 0}},  {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
        {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},  {{0, 0, -1}, {0, 1, 0}, {1, 0, 0}},
    };
    for (const Side& s : kSides) {
        const auto base = static_cast<std::uint32_t>(mesh.positions.size());
        const double su[4] = {-1, 1, 1, -1};
        const double sv[4] = {-1, -1, 1, 1};
        for (int k = 0; k < 4; ++k) {
            mesh.positions.push_back(center + h * (s.n + su[k] * s.u + sv[k] * s.v));
            mesh.normals.push_back(s.n);
        }
        mesh.add_face({base, base + 1, base + 2, base + 3});
    }
    return mesh;
}

MeshCounts cylinder_counts(int segments) noexcept {
    const std::int64_t s = segments;
    return {4 * s + 2, 3 * s};
}

Mesh cylinder_mesh(glm::dvec3 center, double radius, double height, int segments) {
    Mesh mesh;
    const double y_top = center.y + 0.5 * height;
    const double y_bottom = center.y - 0.5 * height;
    auto dir = [&](int j) {
        const double phi = kTwoPi * (j % segments) / segments;
        return glm::dvec3(std::sin(phi), 0.0, std::cos(phi));
    };
    auto add = [&](glm::dvec3 p, glm::dvec3 n) {
        mesh.positions.push_back(p);
        mesh.normals.push_back(n);
        return static_cast<std::uint32_t>(mesh.positions.size() - 1);
    };
    // Side: top ring 0..s-1, bottom ring s..2s-1, radial normals.
    const auto s = static_cast<std::uint32_t>(segments);
    for (int j = 0; j < segments; ++j) {
        const glm::dvec3 d = dir(j);
        add({center.x + radius * d.x, y_top, center.z + radius * d.z}, d);
    }
    for (int j = 0; j < segments; ++j) {
        const glm::dvec3 d = dir(j);
        add({center.x + radius * d.x, y_bottom, center.z + radius * d.z}, d);
    }
    for (std::uint32_t j = 0; j < s; ++j) {
        const std::uint32_t k = (j + 1) % s;
        mesh.add_face({j, s + j, s + k, k});
    }
    // Caps: their own vertices (normal +-y) around a centre vertex.
    for (int cap = 0; cap < 2; ++cap) {
        const bool top = cap == 0;
        const glm::dvec3 n(0.0, top ? 1.0 : -1.0, 0.0);
        const double y = top ? y_top : y_bottom;
        const std::uint32_t c = add({center.x, y, center.z}, n);
        for (int j = 0; j < segments; ++j) {
            const glm::dvec3 d = dir(j);
            add({center.x + radius * d.x, y, center.z + radius * d.z}, n);
        }
        for (std::uint32_t j = 0; j < s; ++j) {
            const std::uint32_t a = c + 1 + j;
            const std::uint32_t b = c + 1 + (j + 1) % s;
            if (top)
                mesh.add_face({c, a, b});
            else
                mesh.add_face({c, b, a});
        }
    }
    return mesh;
}

MeshCounts torus_counts(int segments, int rings) noexcept {
    const std::int64_t n = static_cast<std::int64_t>(segments) * rings;
    return {n, n};
}

Mesh torus_mesh(glm::dvec3 center, double major_radius, double minor_radius, int segments,
                int rings) {
    Mesh mesh;
    // p(phi, psi) = (R + r cos psi) d(phi) + r sin psi y, d(phi) = (sin phi, 0, cos phi);
    // dp/dphi x dp/dpsi points outward along cos psi d + sin psi y.
    for (int j = 0; j < segments; ++j) {
        const double phi = kTwoPi * j / segments;
        const glm::dvec3 d(std::sin(phi), 0.0, std::cos(phi));
        for (int k = 0; k < rings; ++k) {
            const double psi = kTwoPi * k / rings;
            const glm::dvec3 n = std::cos(psi) * d + glm::dvec3(0.0, std::sin(psi), 0.0);
            mesh.positions.push_back(center + major_radius * d + minor_radius * n);
            mesh.normals.push_back(n);
        }
    }
    auto at = [&](int j, int k) {
        return static_cast<std::uint32_t>((j % segments) * rings + (k % rings));
    };
    for (int j = 0; j < segments; ++j)
        for (int k = 0; k < rings; ++k)
            mesh.add_face({at(j, k), at(j + 1, k), at(j + 1, k + 1), at(j, k + 1)});
    return mesh;
}

MeshCounts plane_counts() noexcept { return {4, 1}; }

Mesh plane_mesh(glm::dvec3 center, double size_x, double size_z) {
    Mesh mesh;
    // u = +z, v = +x: u x v = +y.
    const double hx = 0.5 * size_x, hz = 0.5 * size_z;
    const double su[4] = {-1, 1, 1, -1};
    const double sv[4] = {-1, -1, 1, 1};
    for (int k = 0; k < 4; ++k) {
        mesh.positions.push_back(center + glm::dvec3(sv[k] * hx, 0.0, su[k] * hz));
        mesh.normals.push_back({0.0, 1.0, 0.0});
    }
    mesh.add_face({0, 1, 2, 3});
    return mesh;
}

}  // namespace shadelab::core
