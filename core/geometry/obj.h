#pragma once
/// \file
/// Reading Wavefront OBJ text (the subset meshes of a course use): `v x y z [w]`, `vn x y z`,
/// `vt ...` (ignored), `f` with polygons of any vertex count whose corners are `v`, `v/vt`,
/// `v//vn` or `v/vt/vn`, indices 1-based or negative (relative to the end of the list so far).
/// Other statements (`o`, `g`, `s`, `usemtl`, `mtllib`, comments) are ignored.
///
/// A corner's normal belongs to the corner, not to the vertex: an OBJ vertex used with several
/// normals (a sharp edge) becomes one mesh vertex per (v, vn) pair; corners without `vn` share
/// one mesh vertex whose normal the renderer derives from the adjacent faces.

#include <string>
#include <string_view>

#include "core/common/result.h"
#include "core/geometry/mesh.h"

namespace shadelab::core {

/// Upper bounds of what parse_obj(text) produces: `v` lines and `f` lines, and the corners of
/// all faces (mesh vertices are at most the corners). Cheap, allocation-free, for limit checks.
struct ObjCounts {
    std::int64_t positions = 0;
    std::int64_t faces = 0;
    std::int64_t corners = 0;
};
ObjCounts obj_counts(std::string_view text) noexcept;

/// Where and why OBJ text was rejected.
struct ObjError {
    int line = 0;  ///< 1-based
    std::string message;
};

/// Parses OBJ text. Fails (with the line) on a malformed number, a non-finite or out-of-range
/// (|c| > max_coordinate) coordinate, an index of 0 or out of range, a zero-length `vn` that a
/// face uses, or a face of fewer than three corners.
std::expected<Mesh, ObjError> parse_obj(std::string_view text, double max_coordinate);

}  // namespace shadelab::core
