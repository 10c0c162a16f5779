#pragma once
/// \file
/// Tessellation of the scene primitives into polygon meshes in model space, with analytic outward
/// unit normals at the vertices and faces counter-clockwise seen from outside. The `*_counts`
/// functions give the vertex and face counts a call will produce without tessellating, so
/// untrusted `segments` can be checked against the limits first.
///
/// Method: each surface is a parametric patch p(u, v) sampled on a grid; a grid cell becomes the
/// quadrilateral (u, v), (u+1, v), (u+1, v+1), (u, v+1), which is counter-clockwise about the
/// outward normal when dp/du x dp/dv points outward (Foley et al. 11.2; the UV sphere of
/// tinyrenderer's examples). Poles and cap centres become triangle fans.

#include <cstdint>

#include <glm/vec3.hpp>

#include "core/geometry/mesh.h"

namespace shadelab::core {

/// A UV sphere: `segments` slices around its y axis and max(2, segments / 2) stacks; the polar
/// cells are triangles, the others planar quads. Precondition: segments >= 3, radius > 0.
Mesh sphere_mesh(glm::dvec3 center, double radius, int segments);
MeshCounts sphere_counts(int segments) noexcept;

/// An axis-aligned box of full edge lengths `size`: six quads, 24 vertices (normals per face).
Mesh box_mesh(glm::dvec3 center, glm::dvec3 size);
MeshCounts box_counts() noexcept;

/// A capped cylinder about the y axis through `center`, from center.y - height/2 to
/// center.y + height/2: `segments` side quads, each cap a fan of `segments` triangles.
Mesh cylinder_mesh(glm::dvec3 center, double radius, double height, int segments);
MeshCounts cylinder_counts(int segments) noexcept;

/// A torus in the xz plane around the y axis through `center`: `segments` steps around the
/// major circle, `rings` around the tube; one quad per step pair.
Mesh torus_mesh(glm::dvec3 center, double major_radius, double minor_radius, int segments,
                int rings);
MeshCounts torus_counts(int segments, int rings) noexcept;

/// A rectangle in the plane y = center.y facing +y, `size_x` along x and `size_z` along z:
/// one quad.
Mesh plane_mesh(glm::dvec3 center, double size_x, double size_z);
MeshCounts plane_counts() noexcept;

}  // namespace shadelab::core
