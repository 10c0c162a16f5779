// The renderer against independent references: the lecture's formula evaluated by hand for a
// flat cube, an analytic sphere per pixel for Phong (and Gouraud, flat), the (d + K) ratio of
// attenuation, clipping at the near plane, culling, determinism across thread counts.
#include "core/render/renderer.h"

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "core/geometry/primitives.h"
#include "core/raster/parity_fill.h"
#include "core/raster/span_sink.h"
#include "core/render/avx2_paths.h"
#include "core/render/face_rows.h"
#include "core/render/face_seed_fill.h"

namespace shadelab::core {
namespace {

constexpr double kPi = std::numbers::pi;

RenderResult render_ok(const Scene& scene, RenderOptions options) {
    RunControl control;
    auto r = render(scene, options, control);
    EXPECT_TRUE(r.has_value()) << (r ? "" : r.error().message);
    return r ? std::move(*r) : RenderResult{};
}

std::uint8_t byte_of(double v) {
    // round_half_up(255 · clamp(v, 0, 1)), written out here rather than calling quantize().
    v = std::min(1.0, std::max(0.0, v));
    return static_cast<std::uint8_t>(std::floor(255.0 * v + 0.5));
}

/// The camera of the v1 API written out independently of GLM: an orthonormal basis (s, u, −f) and
/// the projections, mapping a world point to pixel coordinates.
struct TestCamera {
    glm::dvec3 eye, f, s, u;
    bool perspective;
    double half_h;  // parallel: half view height; perspective: tan(fov / 2)
    int width, height;
    TestCamera(const Camera& c, int w, int h)
        : eye(c.eye), perspective(c.projection == Projection::kPerspective), width(w), height(h) {
        f = glm::normalize(c.target - c.eye);
        s = glm::normalize(glm::cross(f, c.up));
        u = glm::cross(s, f);
        half_h = perspective ? std::tan(c.fov_y_rad / 2) : c.view_height / 2;
    }
    [[nodiscard]] glm::dvec2 pixel(glm::dvec3 p) const {
        const glm::dvec3 d = p - eye;
        double x = glm::dot(d, s), y = glm::dot(d, u);
        const double aspect = static_cast<double>(width) / height;
        if (perspective) {
            const double z = glm::dot(d, f);
            x /= z;
            y /= z;
        }
        const double x_ndc = x / (half_h * aspect), y_ndc = y / half_h;
        return {(x_ndc + 1) / 2 * width, (1 - y_ndc) / 2 * height};
    }
    /// The ray through the centre of pixel (i, j): origin and unit direction.
    void ray(int i, int j, glm::dvec3& origin, glm::dvec3& dir) const {
        const double aspect = static_cast<double>(width) / height;
        const double x_ndc = (i + 0.5) / width * 2 - 1, y_ndc = 1 - (j + 0.5) / height * 2;
        const double x = x_ndc * half_h * aspect, y = y_ndc * half_h;
        if (perspective) {
            origin = eye;
            dir = glm::normalize(f + x * s + y * u);
        } else {
            origin = eye + x * s + y * u;
            dir = f;
        }
    }
};

// ---- Flat cube, parallel camera, directional light: each face = the formula by hand ---------

TEST(Renderer, FlatCubeFacesEqualTheFormulaByHand) {
    Scene scene;
    scene.width = scene.height = 200;
    scene.camera.projection = Projection::kParallel;
    scene.camera.eye = {4, 3, 5};
    scene.camera.target = {0, 0, 0};
    scene.camera.view_height = 3.0;
    scene.ambient = {0.1, 0.1, 0.1};
    const glm::dvec3 dir(-1, -2, -1.5);  // light travels this way
    scene.lights = {Light{LightType::kDirectional, {}, dir, {0.9, 0.8, 0.7}}};
    Material m;
    m.ka = {1.0, 0.5, 0.2};
    m.kd = {0.6, 0.7, 0.8};
    m.ks = 0.3;
    m.shininess = 5;
    scene.materials = {m};
    scene.objects = {SceneObject{box_mesh({0, 0, 0}, glm::dvec3(1.0)), glm::dmat4(1.0), 0}};
    RenderOptions options;
    options.shading = Shading::kFlat;
    const RenderResult r = render_ok(scene, options);
    EXPECT_EQ(r.stats.faces_drawn, 3);
    EXPECT_EQ(r.stats.faces_culled, 3);

    const TestCamera cam(scene.camera, scene.width, scene.height);
    const glm::dvec3 l = -glm::normalize(dir);
    const glm::dvec3 v = glm::normalize(scene.camera.eye - scene.camera.target);
    for (const glm::dvec3 n : {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1)}) {
        // I = Ia·Ka + Ip·(Kd·max(0, N·L) + Ks·max(0, R·V)^n), R = 2(N·L)N − L.
        const double nl = std::max(0.0, glm::dot(n, l));
        const glm::dvec3 refl = 2 * glm::dot(n, l) * n - l;
        const double spec = nl > 0 ? 0.3 * std::pow(std::max(0.0, glm::dot(refl, v)), 5) : 0.0;
        Rgb8 expected;
        for (int c = 0; c < 3; ++c)
            expected[c] = byte_of(scene.ambient[c] * m.ka[c] +
                                  scene.lights[0].intensity[c] * (m.kd[c] * nl + spec));
        // Sample the face's centre and points 60% of the way to its corners.
        const glm::dvec3 centre = 0.5 * n;
        glm::dvec3 a = n.x != 0 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
        glm::dvec3 b = glm::cross(n, a);
        for (double sa : {0.0, -0.3, 0.3})
            for (double sb : {0.0, -0.3, 0.3}) {
                const glm::dvec2 p = cam.pixel(centre + sa * a + sb * b);
                const Rgb8 got = r.image.at(static_cast<int>(p.x), static_cast<int>(p.y));
                for (int c = 0; c < 3; ++c)
                    EXPECT_NEAR(got[c], expected[c], 1) << "normal " << n.x << n.y << n.z;
            }
    }
}

TEST(Renderer, EqualNormalsMakeGouraudAndPhongEqualFlat) {
    // Box vertices carry their face's normal; a parallel view and a directional light make the
    // model constant over a face, so all three shadings give the same bytes (the property of
    // STYLE.md: Gouraud with equal vertex colours equals flat).
    Scene scene;
    scene.width = scene.height = 96;
    scene.camera.projection = Projection::kParallel;
    scene.camera.eye = {3, 2, 4};
    scene.camera.view_height = 2.5;
    scene.ambient = glm::dvec3(0.2);
    scene.lights = {Light{LightType::kDirectional, {}, {-1, -3, -2}, {1, 1, 1}}};
    scene.materials = {Material{}};
    scene.objects = {SceneObject{box_mesh({0, 0, 0}, {1, 1.2, 0.8}), glm::dmat4(1.0), 0}};
    RenderOptions o;
    o.shading = Shading::kFlat;
    const auto flat = render_ok(scene, o).image.rgb;
    o.shading = Shading::kGouraud;
    const auto gouraud = render_ok(scene, o).image.rgb;
    o.shading = Shading::kPhong;
    const auto phong = render_ok(scene, o).image.rgb;
    int differ_g = 0, differ_p = 0;
    for (std::size_t i = 0; i < flat.size(); ++i) {
        differ_g += std::abs(flat[i] - gouraud[i]) > 1;
        differ_p += std::abs(flat[i] - phong[i]) > 1;
    }
    EXPECT_EQ(differ_g, 0);
    EXPECT_EQ(differ_p, 0);
}

// ---- Sphere: Phong vs the analytic sphere, Gouraud and flat worse ----------------------------

struct SphereErrors {
    double psnr_all;        ///< Phong-style comparison over the interior of the disc
    double rmse_highlight;  ///< over pixels where the true specular term is large
};

Scene sphere_scene(int segments) {
    Scene scene;
    scene.width = scene.height = 160;
    scene.camera.eye = {0, 0, 4};
    scene.camera.fov_y_rad = 40 * kPi / 180;
    scene.ambient = glm::dvec3(0.1);
    scene.lights = {Light{LightType::kPoint, {3, 4, 6}, {}, {1, 1, 1}}};
    Material m;
    m.ka = glm::dvec3(1.0);
    m.kd = {0.7, 0.5, 0.3};
    m.ks = 0.6;
    m.shininess = 30;
    scene.materials = {m};
    scene.objects = {SceneObject{sphere_mesh({0, 0, 0}, 1.0, segments), glm::dmat4(1.0), 0}};
    return scene;
}

/// Compares `image` with the true sphere lit per pixel (ray–sphere intersection and the formula
/// written out here), over pixels whose true normal faces the viewer (N·V > 0.3, away from the
/// silhouette where the polygonal outline differs from the circle).
SphereErrors sphere_errors(const Scene& scene, const Image8& image) {
    const TestCamera cam(scene.camera, scene.width, scene.height);
    const Material& m = scene.materials[0];
    const glm::dvec3 light = scene.lights[0].position;
    double sum = 0, sum_h = 0;
    double count = 0, count_h = 0;
    for (int j = 0; j < scene.height; ++j)
        for (int i = 0; i < scene.width; ++i) {
            glm::dvec3 o, d;
            cam.ray(i, j, o, d);
            const double b = glm::dot(o, d), c = glm::dot(o, o) - 1.0;
            const double disc = b * b - c;
            if (disc <= 0) continue;
            const glm::dvec3 p = o + (-b - std::sqrt(disc)) * d;
            const glm::dvec3 n = p;  // unit sphere at the origin
            const glm::dvec3 v = glm::normalize(scene.camera.eye - p);
            if (glm::dot(n, v) < 0.3) continue;
            const glm::dvec3 l = glm::normalize(light - p);
            const double nl = glm::dot(n, l);
            const glm::dvec3 r = 2 * nl * n - l;
            const double spec = nl > 0 ? m.ks * std::pow(std::max(0.0, glm::dot(r, v)), m.shininess) : 0;
            const bool highlight = spec > 0.05;
            for (int ch = 0; ch < 3; ++ch) {
                const double expected =
                    std::min(1.0, scene.ambient[ch] * m.ka[ch] + m.kd[ch] * std::max(0.0, nl) + spec);
                const double got = image.at(i, j)[ch] / 255.0;
                const double e2 = (got - expected) * (got - expected);
                sum += e2;
                ++count;
                if (highlight) {
                    sum_h += e2;
                    ++count_h;
                }
            }
        }
    EXPECT_GT(count_h, 100);
    return {20 * std::log10(1.0 / std::sqrt(sum / count)), std::sqrt(sum_h / count_h)};
}

TEST(Renderer, PhongMatchesTheTrueSphere) {
    const Scene scene = sphere_scene(192);
    RenderOptions o;
    o.shading = Shading::kPhong;
    const SphereErrors e = sphere_errors(scene, render_ok(scene, o).image);
    RecordProperty("psnr_db", std::to_string(e.psnr_all));
    std::printf("Phong vs the true sphere: PSNR %.2f dB\n", e.psnr_all);
    EXPECT_GE(e.psnr_all, 40.0);
}

TEST(Renderer, GouraudIsWorseThanPhongInTheHighlightAndFlatWorseStill) {
    const Scene scene = sphere_scene(24);
    RenderOptions o;
    o.shading = Shading::kPhong;
    const SphereErrors phong = sphere_errors(scene, render_ok(scene, o).image);
    o.shading = Shading::kGouraud;
    const SphereErrors gouraud = sphere_errors(scene, render_ok(scene, o).image);
    o.shading = Shading::kFlat;
    const SphereErrors flat = sphere_errors(scene, render_ok(scene, o).image);
    std::printf("highlight RMSE: phong %.4f gouraud %.4f flat %.4f; PSNR %.1f / %.1f / %.1f dB\n",
                phong.rmse_highlight, gouraud.rmse_highlight, flat.rmse_highlight, phong.psnr_all,
                gouraud.psnr_all, flat.psnr_all);
    EXPECT_GT(gouraud.rmse_highlight, 1.5 * phong.rmse_highlight);
    EXPECT_GT(flat.rmse_highlight, 1.2 * gouraud.rmse_highlight);
    EXPECT_GT(phong.psnr_all, gouraud.psnr_all);
    EXPECT_GT(gouraud.psnr_all, flat.psnr_all);
}

// ---- Attenuation: Ip / (d + K) ------------------------------------------------------------

/// Two unit squares facing +z, lit head-on by a point light far up the z axis so N·L = 1.
Scene attenuation_scene(Projection projection, glm::dvec3 near_centre, glm::dvec3 far_centre) {
    Scene scene;
    scene.width = 120;
    scene.height = 60;
    scene.camera.projection = projection;
    scene.camera.eye = {0, 0, 6};
    scene.camera.target = {0, 0, 0};
    scene.camera.view_height = 3;
    scene.ambient = glm::dvec3(0.0);
    scene.lights = {Light{LightType::kPoint, {0, 0, 1e7}, {}, {1, 1, 1}}};
    scene.attenuation = true;
    scene.attenuation_k = 1.5;
    Material m;
    m.kd = glm::dvec3(0.9);
    m.ks = 0;
    scene.materials = {m};
    for (const glm::dvec3 c : {near_centre, far_centre}) {
        Mesh quad;
        quad.positions = {c + glm::dvec3(-0.4, -0.4, 0), c + glm::dvec3(0.4, -0.4, 0),
                          c + glm::dvec3(0.4, 0.4, 0), c + glm::dvec3(-0.4, 0.4, 0)};
        quad.add_face({0, 1, 2, 3});
        scene.objects.push_back({quad, glm::dmat4(1.0), 0});
    }
    return scene;
}

TEST(Renderer, AttenuationParallelUsesDistanceFromTheNearestObject) {
    // Depths 4 and 7: d = 0 and 3.
    const Scene scene = attenuation_scene(Projection::kParallel, {-1, 0, 2}, {1, 0, -1});
    RenderOptions o;
    o.shading = Shading::kFlat;
    const Image8 img = render_ok(scene, o).image;
    const TestCamera cam(scene.camera, scene.width, scene.height);
    const glm::dvec2 pn = cam.pixel({-1, 0, 2}), pf = cam.pixel({1, 0, -1});
    const int near_v = img.at(static_cast<int>(pn.x), static_cast<int>(pn.y))[0];
    const int far_v = img.at(static_cast<int>(pf.x), static_cast<int>(pf.y))[0];
    EXPECT_EQ(near_v, byte_of(0.9 / (0.0 + 1.5)));
    EXPECT_EQ(far_v, byte_of(0.9 / (3.0 + 1.5)));
    EXPECT_NEAR(static_cast<double>(near_v) / far_v, (3.0 + 1.5) / (0.0 + 1.5), 0.05);
}

TEST(Renderer, AttenuationPerspectiveUsesDistanceFromTheEye) {
    const glm::dvec3 a(-1, 0, 2), b(1.5, 0, -2);
    const Scene scene = attenuation_scene(Projection::kPerspective, a, b);
    RenderOptions o;
    o.shading = Shading::kFlat;
    const Image8 img = render_ok(scene, o).image;
    const TestCamera cam(scene.camera, scene.width, scene.height);
    const double da = glm::length(scene.camera.eye - a), db = glm::length(scene.camera.eye - b);
    const double nl_a = glm::normalize(scene.lights[0].position - a).z;
    const double nl_b = glm::normalize(scene.lights[0].position - b).z;
    const glm::dvec2 pa = cam.pixel(a), pb = cam.pixel(b);
    EXPECT_EQ(img.at(static_cast<int>(pa.x), static_cast<int>(pa.y))[0], byte_of(0.9 * nl_a / (da + 1.5)));
    EXPECT_EQ(img.at(static_cast<int>(pb.x), static_cast<int>(pb.y))[0], byte_of(0.9 * nl_b / (db + 1.5)));
}

// ---- Clipping, culling ---------------------------------------------------------------------

TEST(Renderer, AFaceCrossingTheNearPlaneIsCutNotDropped) {
    // A floor quad y = 0 from z = +50 (behind the eye) to z = −50, seen from (0, 1, 0) looking
    // along −z: one face, crossing the near plane. The lower half of the image is the floor,
    // uniformly lit by a directional light from above; the upper half is background.
    Scene scene;
    scene.width = 64;
    scene.height = 64;
    scene.camera.eye = {0, 1, 0};
    scene.camera.target = {0, 1, -1};
    scene.ambient = glm::dvec3(0.0);
    scene.lights = {Light{LightType::kDirectional, {}, {0, -1, 0}, {1, 1, 1}}};
    Material m;
    m.kd = glm::dvec3(0.5);
    m.ks = 0;
    scene.materials = {m};
    scene.objects = {SceneObject{plane_mesh({0, 0, 0}, 100, 100), glm::dmat4(1.0), 0}};
    RenderOptions o;
    o.shading = Shading::kFlat;
    const RenderResult r = render_ok(scene, o);
    EXPECT_EQ(r.stats.faces_clipped, 1);
    EXPECT_EQ(r.stats.faces_drawn, 1);
    for (int x = 0; x < 64; ++x) {
        EXPECT_EQ(r.image.at(x, 63)[0], byte_of(0.5)) << x;  // the floor right under the eye
        EXPECT_EQ(r.image.at(x, 0)[0], 0) << x;              // the sky
    }
}

TEST(Renderer, FacesBeyondFarAreOutside) {
    Scene scene = sphere_scene(12);
    scene.camera.far = 2.0;  // the sphere spans distances 3..5
    const RenderResult r = render_ok(scene, RenderOptions{});
    EXPECT_EQ(r.stats.faces_drawn, 0);
    EXPECT_EQ(r.stats.faces_outside, r.stats.faces);
}

TEST(Renderer, CullingDropsBackFacesWithoutChangingTheImage) {
    Scene scene = sphere_scene(16);
    scene.objects.push_back({box_mesh({0.8, 0.5, 0.5}, glm::dvec3(0.6)), glm::dmat4(1.0), 0});
    RenderOptions o;
    o.shading = Shading::kGouraud;
    const RenderResult culled = render_ok(scene, o);
    o.cull_backfaces = false;
    const RenderResult all = render_ok(scene, o);
    EXPECT_GT(culled.stats.faces_culled, 0);
    EXPECT_EQ(all.stats.faces_culled, 0);
    EXPECT_EQ(culled.image.rgb, all.image.rgb);
}

TEST(Renderer, ClockwiseFacesAreCulled) {
    // The same triangle both ways round, in front of the camera.
    Scene scene;
    scene.width = scene.height = 32;
    scene.camera.eye = {0, 0, 3};
    scene.materials = {Material{}};
    Mesh ccw, cw;
    ccw.positions = cw.positions = {{-1, -1, 0}, {1, -1, 0}, {0, 1, 0}};
    ccw.add_face({0, 1, 2});
    cw.add_face({0, 2, 1});
    scene.objects = {SceneObject{ccw, glm::dmat4(1.0), 0}};
    EXPECT_EQ(render_ok(scene, {}).stats.faces_drawn, 1);
    scene.objects = {SceneObject{cw, glm::dmat4(1.0), 0}};
    const RenderResult r = render_ok(scene, {});
    EXPECT_EQ(r.stats.faces_culled, 1);
    EXPECT_EQ(r.stats.pixels_shaded, 0);
}

TEST(Renderer, MirroringTransformKeepsFacesFront) {
    Scene scene = sphere_scene(16);
    glm::dmat4 mirror(1.0);
    mirror[0][0] = -1.0;
    const RenderResult plain = render_ok(scene, {});
    scene.objects[0].world_from_model = mirror;
    const RenderResult mirrored = render_ok(scene, {});
    EXPECT_EQ(plain.stats.faces_culled, mirrored.stats.faces_culled);
    EXPECT_GT(mirrored.stats.pixels_shaded, 0);
}

TEST(Renderer, DegenerateInputRendersByTheRules) {
    Scene scene;
    scene.width = scene.height = 32;
    scene.materials = {Material{}};
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}};
    m.add_face({0, 1, 2});     // collinear
    m.add_face({0, 0, 3});     // repeated vertex
    m.add_face({0, 1, 3});     // fine
    scene.objects = {SceneObject{m, glm::dmat4(1.0), 0}, SceneObject{Mesh{}, glm::dmat4(1.0), 0}};
    glm::dmat4 flatten(1.0);
    flatten[1][1] = 0.0;  // a singular transform: every face degenerate
    scene.objects.push_back({box_mesh({0, 0, 0}, glm::dvec3(1.0)), flatten, 0});
    const RenderResult r = render_ok(scene, {});
    EXPECT_EQ(r.stats.faces_degenerate, 2 + 4);  // the flattened box keeps its top and bottom
    EXPECT_GT(r.stats.pixels_shaded, 0);
}

// ---- Determinism, cancel, progress ----------------------------------------------------------

Scene busy_scene() {
    Scene scene = sphere_scene(40);
    scene.width = 150;
    scene.height = 97;  // not a multiple of the band height
    scene.objects.push_back({box_mesh({0.7, 0.6, 0.6}, glm::dvec3(0.5)), glm::dmat4(1.0), 0});
    scene.objects.push_back({torus_mesh({0, -0.2, 0.3}, 1.0, 0.2, 30, 12), glm::dmat4(1.0), 0});
    scene.lights.push_back(Light{LightType::kDirectional, {}, {1, -1, -1}, {0.3, 0.3, 0.3}});
    scene.attenuation = true;
    return scene;
}

TEST(Renderer, BytesDoNotDependOnTheThreadCount) {
    const Scene scene = busy_scene();
    for (Shading shading : {Shading::kFlat, Shading::kGouraud, Shading::kPhong})
        for (FaceFill fill : {FaceFill::kParity, FaceFill::kSeed}) {
            RenderOptions o;
            o.shading = shading;
            o.fill = fill;
            o.threads = 1;
            const RenderResult one = render_ok(scene, o);
            for (int threads : {2, 3, 7}) {
                o.threads = threads;
                const RenderResult many = render_ok(scene, o);
                EXPECT_EQ(one.image.rgb, many.image.rgb) << threads;
                EXPECT_EQ(one.stats.pixels_shaded, many.stats.pixels_shaded);
                EXPECT_EQ(render_ok(scene, o).image.rgb, many.image.rgb);
            }
        }
}

// The renderer keeps its per-render arrays per thread from one render to the next: what a
// previous render (bigger, smaller, clipped, canceled) left in them must never show.
TEST(Renderer, BytesDoNotDependOnThePreviousRenderOfTheThread) {
    const Scene scene = busy_scene();
    Scene other = sphere_scene(90);
    other.camera.eye = {0.2, 0.1, 1.2};  // inside the near plane's reach: faces are clipped
    for (Shading shading : {Shading::kFlat, Shading::kGouraud, Shading::kPhong}) {
        RenderOptions o;
        o.shading = shading;
        o.threads = 2;
        RenderResult fresh;
        std::thread([&] { fresh = render_ok(scene, o); }).join();  // a thread's first render
        render_ok(other, o);
        EXPECT_EQ(render_ok(scene, o).image.rgb, fresh.image.rgb);
        {
            RunControl control;
            control.request_cancel();
            EXPECT_FALSE(render(other, o, control).has_value());
        }
        const RenderResult after = render_ok(scene, o);
        EXPECT_EQ(after.image.rgb, fresh.image.rgb);
        EXPECT_EQ(after.stats.pixels_shaded, fresh.stats.pixels_shaded);
        EXPECT_EQ(after.stats.faces_drawn, fresh.stats.faces_drawn);
    }
}

TEST(Renderer, CancelStopsAndProgressReachesOne) {
    const Scene scene = busy_scene();
    RunControl canceled;
    canceled.request_cancel();
    auto r = render(scene, {}, canceled);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code, ErrorCode::kCanceled);
    RunControl control;
    ASSERT_TRUE(render(scene, {}, control).has_value());
    EXPECT_DOUBLE_EQ(control.progress(), 1.0);
}

TEST(Renderer, RejectsBrokenPreconditions) {
    Scene scene;
    scene.camera.target = scene.camera.eye;
    RunControl control;
    EXPECT_FALSE(render(scene, {}, control).has_value());
    scene = Scene{};
    scene.camera.up = {0, 0, 1};  // parallel to the view direction
    EXPECT_FALSE(render(scene, {}, control).has_value());
}

// ---- Seed-filled faces -------------------------------------------------------------------

struct Recorder final : SpanSink {
    std::vector<std::vector<int>> rows;
    explicit Recorder(int h) : rows(static_cast<std::size_t>(h)) {}
    void span(int y, int x0, int x1) override {
        for (int x = x0; x < x1; ++x) rows[static_cast<std::size_t>(y)].push_back(x);
    }
};

TEST(FaceSeedFill, CoversTheParityPixelsAndStaysNearThem) {
    const int w = 40, h = 30;
    const std::vector<Contour> polygons = {
        {{3.2, 2.7}, {35.5, 6.1}, {20.3, 27.9}},                           // triangle
        {{2, 2}, {38, 2}, {38, 28}, {20, 10}, {2, 28}},                     // concave
        {{-10, -5}, {50, 3}, {15, 40}},                                     // off the canvas
        {{5.5, 5.5}, {30.5, 6.0}, {5.5, 6.5}},                              // sliver
    };
    for (const Contour& poly : polygons)
        for (int conn : {4, 8}) {
            Recorder parity(h);
            parity_fill(std::span<const Contour>(&poly, 1), w, h, parity);
            std::vector<RowSpan> spans;
            seed_fill_face(poly, w, h, conn, spans);
            std::vector<std::uint8_t> covered(static_cast<std::size_t>(w * h), 0);
            for (const RowSpan& s : spans) {
                ASSERT_LT(s.x0, s.x1);
                for (int x = s.x0; x < s.x1; ++x) covered[static_cast<std::size_t>(s.y * w + x)] = 1;
            }
            for (int y = 0; y < h; ++y)
                for (int x : parity.rows[static_cast<std::size_t>(y)])
                    EXPECT_TRUE(covered[static_cast<std::size_t>(y * w + x)]) << x << "," << y;
            // Every covered pixel is within one pixel of the polygon's parity pixels or its
            // vertices' pixels (the outline's width).
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    if (!covered[static_cast<std::size_t>(y * w + x)]) continue;
                    bool near = false;
                    for (int dy = -1; dy <= 1 && !near; ++dy) {
                        const int yy = y + dy;
                        if (yy < 0 || yy >= h) continue;
                        for (int xx : parity.rows[static_cast<std::size_t>(yy)])
                            near = near || std::abs(xx - x) <= 1;
                    }
                    for (const auto& v : poly)
                        near = near || (std::abs(std::floor(v.x) - x) <= 1 && std::abs(std::floor(v.y) - y) <= 1);
                    // Edges of a sliver: the outline lies on segments; allow pixels the
                    // segment passes within one pixel of.
                    for (std::size_t k = 0; k < poly.size() && !near; ++k) {
                        const glm::dvec2 a = poly[k], b = poly[(k + 1) % poly.size()];
                        const glm::dvec2 p(x + 0.5, y + 0.5);
                        const glm::dvec2 ab = b - a;
                        const double t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
                        near = glm::length(a + t * ab - p) <= 2.0;  // staircase + floor()
                    }
                    EXPECT_TRUE(near) << x << "," << y << " polygon " << poly.size() << "@" << poly[0].x << " conn " << conn;
                }
        }
}

}  // namespace
}  // namespace shadelab::core

namespace shadelab::core {
namespace {

// ---- The band walk is the parity fill ------------------------------------------------------

struct CrossingRecorder final : CrossingSink {
    struct Span {
        int y, x0, x1;
        double xl, tl, xr, tr;
        std::uint32_t el, er;
        bool operator==(const Span&) const = default;
    };
    std::vector<Span> spans;
    void span(int y, int x0, int x1, const EdgeCrossing& l, const EdgeCrossing& r) override {
        spans.push_back({y, x0, x1, l.x, l.t, r.x, r.t, l.edge, r.edge});
    }
};

TEST(FaceRows, WalkGivesExactlyTheParityFillSpansAndCrossings) {
    // Random polygons of 3..12 vertices on a half-pixel grid (ties on centres, horizontal and
    // shared edges, self-intersections) and off the canvas; every band split.
    std::uint64_t state = 12345;
    auto next = [&](int lo, int hi) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return lo + static_cast<int>((state >> 33) % static_cast<std::uint64_t>(hi - lo + 1));
    };
    const int w = 23, h = 19;
    for (int trial = 0; trial < 3000; ++trial) {
        const int n = next(3, 12);
        std::vector<glm::dvec3> poly;
        Contour contour;
        for (int i = 0; i < n; ++i) {
            const double x = next(-10, 2 * w + 10) * 0.5 + (trial % 3 == 0 ? next(0, 99) * 1e-3 : 0.0);
            const double y = next(-10, 2 * h + 10) * 0.5;
            poly.push_back({x, y, 0.0});
            contour.push_back({x, y});
        }
        CrossingRecorder reference;
        parity_fill(std::span<const Contour>(&contour, 1), w, h, reference);
        CrossingRecorder banded;
        const int band = next(1, 7);
        for (int y0 = 0; y0 < h; y0 += band)
            walk_face_rows(poly, w, h, y0, std::min(h, y0 + band),
                           [&](int y, int x0, int x1, const EdgeCrossing& l, const EdgeCrossing& r) {
                               banded.span(y, x0, x1, l, r);
                           });
        ASSERT_EQ(reference.spans, banded.spans) << "trial " << trial;
    }
}

// The four-lane triangle walk of the AVX2 path shares the walker's edge setup (scan_edge) but
// computes a row's crossings and edge parameters in one four-lane division and orders them
// without a branch: it must give walk_face_rows' spans and crossings bit for bit.
TEST(FaceRows, FourLaneTriangleWalkIsTheWalkerBitForBit) {
    if (resolve_simd(Simd::kAvx2) != Simd::kAvx2) GTEST_SKIP() << "no AVX2 on this CPU";
    std::mt19937_64 rng(20261217);
    std::uniform_int_distribution<int> grid(-12, 2 * 40 + 12);
    std::uniform_real_distribution<double> any(-15.0, 55.0);
    const int w = 37, h = 41;
    const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
    std::vector<pipeline::avx2::TriangleRow> quad_rows;
    int spans = 0;
    for (int trial = 0; trial < 20000; ++trial) {
        // Half-pixel grids (ties on centres, horizontal edges, shared x), arbitrary doubles,
        // thin slivers and degenerate triangles, on and off the canvas.
        glm::dvec3 s[3];
        for (auto& p : s) {
            p = trial % 2 == 0 ? glm::dvec3(grid(rng) * 0.5, grid(rng) * 0.5, 0.0)
                               : glm::dvec3(any(rng), any(rng), 0.0);
        }
        if (trial % 7 == 3) s[2] = s[0] + 1e-9 * (s[1] - s[0]);
        if (trial % 11 == 5) s[1].y = s[0].y;
        int vrow[3];
        for (int k = 0; k < 3; ++k) vrow[k] = vertex_first_row(s[k], h);
        const int band = 1 + static_cast<int>(rng() % 9);
        for (int y0 = 0; y0 < h; y0 += band) {
            const int y1 = std::min(h, y0 + band);
            std::vector<CrossingRecorder::Span> want;
            walk_face_rows<false>(std::span<const glm::dvec3>(s, 3), vrow, w, h, y0, y1,
                                  [&](int y, int x0, int x1, const EdgeCrossing& l,
                                      const EdgeCrossing& r) {
                                      want.push_back({y, x0, x1, l.x, l.t, r.x, r.t, l.edge,
                                                      r.edge});
                                  });
            ASSERT_TRUE(pipeline::avx2::triangle_rows(s, vrow, y0, y1, w, quad_rows));
            ASSERT_EQ(quad_rows.size(), want.size()) << "trial " << trial << " band " << y0;
            for (std::size_t i = 0; i < want.size(); ++i) {
                const auto& a = quad_rows[i];
                const auto& b = want[i];
                const std::string where =
                    "trial " + std::to_string(trial) + " row " + std::to_string(b.y);
                ASSERT_EQ(a.y, b.y) << where;
                ASSERT_EQ(a.x0, b.x0) << where;
                ASSERT_EQ(a.x1, b.x1) << where;
                ASSERT_EQ(bits(a.xl), bits(b.xl)) << where;
                ASSERT_EQ(bits(a.xr), bits(b.xr)) << where;
                ASSERT_EQ(bits(a.tl), bits(b.tl)) << where;
                ASSERT_EQ(bits(a.tr), bits(b.tr)) << where;
                ASSERT_EQ(a.kl, b.el) << where;
                ASSERT_EQ(a.kr, b.er) << where;
                const double width = b.xr - b.xl;
                ASSERT_EQ(bits(a.inv), bits(width > 0.0 ? 1.0 / width : 0.0)) << where;
                ++spans;
            }
        }
    }
    EXPECT_GT(spans, 100000);  // the trials reach many rows, not only empty ones
    // A vertex that is not finite: nothing walked (the walker drops its edges).
    glm::dvec3 bad[3] = {{1, 1, 0}, {std::nan(""), 5, 0}, {8, 9, 0}};
    int vrow[3] = {1, 5, 9};
    EXPECT_FALSE(pipeline::avx2::triangle_rows(bad, vrow, 0, h, w, quad_rows));
}

}  // namespace
}  // namespace shadelab::core

namespace shadelab::core {
namespace {

TEST(Renderer, SeedFilledFacesCoverAtLeastTheParityPixels) {
    Scene scene = sphere_scene(10);
    scene.background = {0, 0, 1};  // no lit surface is pure blue here
    for (int conn : {4, 8}) {
        RenderOptions parity;
        RenderOptions seed;
        seed.fill = FaceFill::kSeed;
        seed.connectivity = conn;
        const RenderResult p = render_ok(scene, parity);
        const RenderResult s = render_ok(scene, seed);
        int extra = 0;
        for (int y = 0; y < scene.height; ++y)
            for (int x = 0; x < scene.width; ++x) {
                const bool bg_p = p.image.at(x, y) == Rgb8{0, 0, 255};
                const bool bg_s = s.image.at(x, y) == Rgb8{0, 0, 255};
                EXPECT_FALSE(!bg_p && bg_s) << x << "," << y;
                extra += bg_p && !bg_s;
            }
        EXPECT_GT(extra, 0);  // the silhouette's outline pixels
        EXPECT_GE(s.stats.pixels_filled, p.stats.pixels_filled);
    }
}

}  // namespace
}  // namespace shadelab::core

namespace shadelab::core {
namespace {

/// FNV-1a hashes of random small-triangle renders (flat, Gouraud, Phong; gamma 1 and 2.2; near
/// plane cuts; faces at the image borders; 1-3 threads) with the loops of `simd`, one line each.
std::string random_render_hashes(Simd simd) {
    std::mt19937_64 rng(20261215);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::string out;
    for (int i = 0; i < 60; ++i) {
        Scene s;
        s.width = 17 + static_cast<int>(rng() % 90);
        s.height = 17 + static_cast<int>(rng() % 90);
        s.camera.eye = {0.3 * u(rng), 0.3 * u(rng), 1.6 + 0.6 * u(rng)};
        s.camera.near = i % 4 == 0 ? 1.2 : 0.1;  // every fourth scene cuts faces at the near plane
        if (i % 5 == 0) {
            s.camera.projection = Projection::kParallel;
            s.camera.view_height = 2.2;
        }
        s.ambient = glm::dvec3(0.1);
        s.lights = {Light{LightType::kPoint, {2 * u(rng), 2 * u(rng), 4}, {}, {1, 0.9, 0.8}}};
        Material m;
        m.kd = {0.7, 0.5, 0.3};
        m.ks = 0.4;
        m.shininess = 20;
        s.materials = {m};
        Mesh mesh;
        const int triangles = 1 + static_cast<int>(rng() % 200);
        for (int t = 0; t < triangles; ++t) {
            const auto base = static_cast<std::uint32_t>(mesh.positions.size());
            const glm::dvec3 c(1.1 * u(rng), 1.1 * u(rng), 0.8 * u(rng));
            const double r = rng() % 4 == 0 ? 0.6 : 0.06;  // mostly a few pixels, some large
            for (std::uint32_t k = 0; k < 3; ++k) {
                mesh.positions.push_back(c + r * glm::dvec3(u(rng), u(rng), 0.3 * u(rng)));
                mesh.normals.push_back(glm::dvec3(0.3 * u(rng), 0.3 * u(rng), 1.0));
            }
            mesh.add_face({base, base + 1, base + 2});
        }
        s.objects = {SceneObject{mesh, glm::dmat4(1.0), 0}};
        for (Shading shading : {Shading::kFlat, Shading::kGouraud, Shading::kPhong}) {
            RenderOptions o;
            o.shading = shading;
            o.threads = 1 + i % 3;
            o.cull_backfaces = i % 2 == 0;
            o.gamma = i % 3 == 0 ? 2.2 : 1.0;
            o.simd = simd;
            const RenderResult r = render_ok(s, o);
            std::uint64_t h = 1469598103934665603ull;
            for (std::uint8_t b : r.image.rgb) h = (h ^ b) * 1099511628211ull;
            out += std::to_string(h) + " " + std::to_string(r.stats.pixels_shaded) + "\n";
        }
    }
    return out;
}

// The AVX2 paths (the triangle walk with its four-lane divisions and roundings, the masked
// pixel quads, the four-vertex projection), the two-lane paths and the one-lane reference, in
// this process: every image must hash the same.
TEST(RendererPaths, AvxSse2AndScalarPathsGiveTheSameBytes) {
    const std::string scalar = random_render_hashes(Simd::kScalar);
    EXPECT_EQ(random_render_hashes(Simd::kSse2), scalar);
    if (resolve_simd(Simd::kAvx2) != Simd::kAvx2) GTEST_SKIP() << "no AVX2 on this CPU";
    EXPECT_EQ(random_render_hashes(Simd::kAvx2), scalar);
}

// Scenes of several objects through the geometry stages' paths: a sphere whose normals are
// partly derived (zeros) beside a mirrored box, a torus of quads and of triangles, degenerate
// faces and an empty object, cut by the near plane in one view; flat, Gouraud and Phong, parity
// and seed fill, one thread and three. The four-lane world transform, face quads and flat
// quads, and Gouraud's lighting of the kept faces' vertices must give the one-lane bytes.
std::string object_scene_hashes(Simd simd, std::int64_t* clipped = nullptr,
                                std::int64_t* degenerate = nullptr) {
    std::string out;
    for (int view = 0; view < 2; ++view) {
        Scene s;
        s.width = 97;
        s.height = 71;
        s.camera.eye = {0.3, 0.2, view == 0 ? 3.0 : 2.2};
        s.camera.near = view == 0 ? 0.1 : 1.9;  // the second view cuts the nearest faces
        s.ambient = glm::dvec3(0.1);
        s.lights = {Light{LightType::kPoint, {3, 4, 5}, {}, {1, 0.9, 0.8}}};
        Material a, b;
        a.kd = {0.7, 0.4, 0.3};
        a.ks = 0.5;
        a.shininess = 32;
        b.kd = {0.2, 0.6, 0.3};
        b.ks = 0.3;
        b.shininess = 8;
        s.materials = {a, b};
        Mesh sphere = triangulate_fan(sphere_mesh({0, 0, 0}, 1.0, 23));
        for (std::size_t v = 0; v < sphere.normals.size(); v += 3) sphere.normals[v] = glm::dvec3(0.0);
        glm::dmat4 mirror(1.0);
        mirror[0][0] = -1.0;
        mirror[3] = glm::dvec4(0.9, 0.4, 0.3, 1.0);
        glm::dmat4 left(1.0);
        left[3] = glm::dvec4(-0.8, -0.5, 0.5, 1.0);
        Mesh flat_faces;  // two degenerate faces and a quad
        flat_faces.positions = {{0, 0, 1}, {0.5, 0, 1}, {0.5, 0, 1}, {0.2, 0.3, 1.2}};
        flat_faces.add_face({0, 1, 2});
        flat_faces.add_face({3, 3, 3});
        flat_faces.add_face({0, 1, 3, 2});
        s.objects = {SceneObject{sphere, glm::dmat4(1.0), 0},
                     SceneObject{box_mesh({0, 0, 0}, glm::dvec3(0.7)), mirror, 1},
                     SceneObject{torus_mesh({0, 0, 0}, 0.6, 0.2, 12, 6), left, 0},
                     SceneObject{triangulate_fan(torus_mesh({0, 0, 0}, 0.5, 0.15, 9, 5)), mirror, 1},
                     SceneObject{flat_faces, glm::dmat4(1.0), 1},
                     SceneObject{Mesh{}, glm::dmat4(1.0), 0}};
        for (Shading shading : {Shading::kFlat, Shading::kGouraud, Shading::kPhong})
            for (FaceFill fill : {FaceFill::kParity, FaceFill::kSeed})
                for (int threads : {1, 3}) {
                    RenderOptions o;
                    o.shading = shading;
                    o.fill = fill;
                    o.threads = threads;
                    o.simd = simd;
                    const RenderResult r = render_ok(s, o);
                    if (clipped != nullptr) *clipped += r.stats.faces_clipped;
                    if (degenerate != nullptr) *degenerate += r.stats.faces_degenerate;
                    std::uint64_t h = 1469598103934665603ull;
                    for (std::uint8_t byte : r.image.rgb) h = (h ^ byte) * 1099511628211ull;
                    out += std::to_string(h) + " " + std::to_string(r.stats.faces_drawn) + " " +
                           std::to_string(r.stats.faces_culled) + " " +
                           std::to_string(r.stats.faces_clipped) + " " +
                           std::to_string(r.stats.faces_degenerate) + " " +
                           std::to_string(r.stats.pixels_shaded) + "\n";
                }
    }
    return out;
}

TEST(RendererPaths, ObjectScenesGiveTheSameBytesOnEveryPath) {
    std::int64_t clipped = 0, degenerate = 0;
    const std::string scalar = object_scene_hashes(Simd::kScalar, &clipped, &degenerate);
    // The scenes reach what they are for: cut faces and degenerate ones.
    EXPECT_GT(clipped, 0);
    EXPECT_GT(degenerate, 0);
    EXPECT_EQ(object_scene_hashes(Simd::kSse2), scalar);
    if (resolve_simd(Simd::kAvx2) != Simd::kAvx2) GTEST_SKIP() << "no AVX2 on this CPU";
    EXPECT_EQ(object_scene_hashes(Simd::kAvx2), scalar);
}

}  // namespace
}  // namespace shadelab::core
