#pragma once
/// \file
/// A 3D scene as value types (no JSON): canvas, camera, lights, materials and meshes with their
/// model-to-world transforms, plus the options of one render and the counts it reports.

#include <cstdint>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "core/common/simd.h"
#include "core/geometry/mesh.h"
#include "core/render/camera.h"
#include "core/shading/illumination.h"

namespace shadelab::core {

/// A mesh placed in the world.
struct SceneObject {
    Mesh mesh;                          ///< model space
    glm::dmat4 world_from_model{1.0};   ///< affine; normals use its cofactor matrix
    std::uint32_t material = 0;         ///< index into Scene::materials
};

/// Everything a render draws. Precondition (api checks it): width, height >= 1, every object's
/// material index valid, indices in range, validate(camera) is nullopt, attenuation_k > 0.
struct Scene {
    int width = 256;
    int height = 256;
    glm::dvec3 background{0.0};  ///< written as given (no gamma): a display colour
    Camera camera;
    glm::dvec3 ambient{0.0};     ///< Ia
    std::vector<Light> lights;
    bool attenuation = false;
    double attenuation_k = 1.0;  ///< K of Ip / (d + K)
    std::vector<Material> materials;
    std::vector<SceneObject> objects;
};

enum class Shading { kFlat, kGouraud, kPhong };

/// How faces are filled: parity (even-odd scanline fill) or seed fill of the face's rasterized
/// outline (see renderer.h for how the two relate).
enum class FaceFill { kParity, kSeed };

class Executor;
class RenderArena;


struct RenderOptions {
    Shading shading = Shading::kPhong;
    FaceFill fill = FaceFill::kParity;
    int connectivity = 4;         ///< seed fill: 4 or 8
    bool cull_backfaces = true;
    double gamma = 1.0;           ///< > 0
    int threads = 0;              ///< without an executor: threads; 0: the hardware's
    Simd simd = Simd::kAuto;
    /// Where the stages run (not owned); null: a pool of `threads` started for this render.
    Executor* executor = nullptr;
    /// The render's scratch memory, kept for the next render (not owned; one render at a time);
    /// null: memory allocated for this render alone.
    RenderArena* arena = nullptr;
};

/// What a render did. Every count is independent of the thread count.
struct RenderStats {
    std::int64_t vertices = 0;          ///< after tessellation, all objects
    std::int64_t faces = 0;             ///< input faces, all objects
    std::int64_t faces_drawn = 0;       ///< faces that reached the fill (after clip and cull)
    std::int64_t faces_culled = 0;      ///< back faces dropped (clockwise in NDC)
    std::int64_t faces_clipped = 0;     ///< faces cut by the near or far plane (and drawn)
    std::int64_t faces_outside = 0;     ///< faces entirely beyond the near or far plane
    std::int64_t faces_degenerate = 0;  ///< zero-area faces (Newell normal 0), skipped
    std::int64_t pixels_filled = 0;     ///< pixels the fills produced, over all faces
    std::int64_t pixels_shaded = 0;     ///< pixels that passed the depth test and were written
    std::int64_t bands = 0;             ///< bands of rows rendered (fixed by the height)
};

}  // namespace shadelab::core
