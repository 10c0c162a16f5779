// The three widths of the renderer's loops (core/shading/lanes.h: one lane, two, four) against
// each other and against the lecture's model written out here, all in this process: the
// illumination kernel bit for bit on random points (also on the eight lanes of the Phong flush), and whole renders byte for byte on random
// scenes that reach every path (flat, Gouraud, Phong; parity and seed fill; faces cut by the
// near plane, faces without normals, polygons too big for the row walker, W curves, directional
// and attenuated lights, parallel and perspective cameras, gamma).

#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "core/geometry/primitives.h"
#include "core/render/avx2_paths.h"
#include "core/render/pipeline.h"
#include "core/render/renderer.h"
#include "core/shading/illumination.h"
#include "core/shading/lanes.h"

#include "core/render/span_loops.h"

namespace shadelab::core {
namespace {

/// The lecture's model for one point, written out plainly: I = Ia·Ka + Σ Ip·f·(Kd·N·L + W·(R·V)^n)
/// with the operations in the order the kernel documents (GLM's dot order, one division per
/// normalization), so the kernel must match it bit for bit.
glm::dvec3 lecture_model(const Lighting& lighting, const Material& material, const glm::dvec3& p,
                         const glm::dvec3& n) {
    const auto normalize = [](const glm::dvec3& v) {
        const double len2 = glm::dot(v, v);
        return len2 > 0.0 ? v * (1.0 / std::sqrt(len2)) : glm::dvec3(0.0);
    };
    glm::dvec3 intensity = lighting.ambient * material.ka;
    if (lighting.lights.empty()) return intensity;
    const glm::dvec3 v = lighting.perspective ? normalize(lighting.eye - p) : lighting.view_to_eye;
    double f = 1.0;
    if (lighting.attenuation) {
        const double d = lighting.perspective
                             ? std::sqrt(glm::dot(lighting.eye - p, lighting.eye - p))
                             : std::max(0.0, -glm::dot(p - lighting.eye, lighting.view_to_eye) -
                                                 lighting.min_depth);
        f = 1.0 / (d + lighting.k);
    }
    for (std::size_t i = 0; i < lighting.lights.size(); ++i) {
        const Light& light = lighting.lights[i];
        const bool point = light.type == LightType::kPoint;
        const glm::dvec3 l = point ? normalize(light.position - p) : lighting.directional_l[i];
        const double n_dot_l = glm::dot(n, l);
        if (!(n_dot_l > 0.0)) continue;
        const glm::dvec3 r = 2.0 * n_dot_l * n - l;
        const double r_dot_v = glm::dot(r, v);
        const double w = material.w_curve.empty()
                             ? material.ks
                             : specular_w(material, std::acos(std::min(1.0, n_dot_l)) *
                                                        (180.0 / std::numbers::pi));
        double specular = 0.0;
        const double s = material.shininess;
        if (r_dot_v > 0.0) {
            specular = w * (s >= 0 && s <= 4096 && s == std::floor(s)
                                ? integer_power(r_dot_v, static_cast<unsigned>(s))
                                : std::pow(r_dot_v, s));
        } else if (s == 0.0) {
            specular = w;
        }
        const glm::dvec3 ip = point && lighting.attenuation ? f * light.intensity : light.intensity;
        intensity += ip * (material.kd * n_dot_l + specular);
    }
    return intensity;
}

void expect_same_bits(const glm::dvec3& got, const glm::dvec3& want, const std::string& where) {
    for (int c = 0; c < 3; ++c)
        ASSERT_EQ(std::bit_cast<std::uint64_t>(got[c]), std::bit_cast<std::uint64_t>(want[c]))
            << where << " channel " << c;
}

TEST(SimdPaths, KernelOnEveryWidthIsTheLectureModelBitForBit) {
    std::mt19937_64 rng(20261217);
    std::uniform_real_distribution<double> u(-3.0, 3.0), c(0.0, 1.0);
    const double shininess[] = {0.0, 1.0, 7.0, 32.0, 200.0, 7.5, 5000.0};
    const bool avx2 = resolve_simd(Simd::kAvx2) == Simd::kAvx2;
    for (int trial = 0; trial < 300; ++trial) {
        Lighting lighting;
        lighting.ambient = {c(rng), c(rng), c(rng)};
        lighting.perspective = trial % 2 == 0;
        lighting.eye = {u(rng), u(rng), u(rng) + 4.0};
        lighting.view_to_eye = glm::normalize(glm::dvec3(u(rng), u(rng), 2.0));
        lighting.attenuation = trial % 3 != 0;
        lighting.k = 0.1 + c(rng);
        lighting.min_depth = c(rng);
        for (int i = 0; i < trial % 4; ++i)
            lighting.lights.push_back(Light{(trial + i) % 2 == 0 ? LightType::kPoint
                                                                 : LightType::kDirectional,
                                            {u(rng), u(rng), u(rng)},
                                            {u(rng), u(rng), u(rng) - 4.0},
                                            {c(rng), c(rng), c(rng)}});
        finish_lighting(lighting);
        Material m;
        m.ka = {c(rng), c(rng), c(rng)};
        m.kd = {c(rng), c(rng), c(rng)};
        m.ks = c(rng);
        m.shininess = shininess[trial % 7];
        if (trial % 5 == 1) m.w_curve = {{0.0, 0.1}, {45.0, 0.3}, {90.0, 0.9}};
        const IlluminationKernel kernel(lighting, m);
        // Four points; the eye's and a light's own position among them now and then.
        glm::dvec3 p[4], n[4], want[4];
        for (int k = 0; k < 4; ++k) {
            p[k] = {u(rng), u(rng), u(rng)};
            if (trial % 7 == 3 && k == 1) p[k] = lighting.eye;
            if (trial % 11 == 5 && k == 2 && !lighting.lights.empty())
                p[k] = lighting.lights[0].position;
            n[k] = (trial + k) % 10 == 0 ? glm::dvec3(0.0)
                                          : glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)));
            want[k] = lecture_model(lighting, m, p[k], n[k]);
            const std::string where = "trial " + std::to_string(trial) + " point " +
                                      std::to_string(k);
            expect_same_bits(kernel(p[k], n[k]), want[k], where + " one lane");
            expect_same_bits(illuminate(lighting, m, p[k], n[k]), want[k], where + " illuminate");
        }
        // Two lanes: points 0 and 1, then 2 and 3.
        for (int pair = 0; pair < 2; ++pair) {
            LaneVec3<Lane2> pp, nn;
            for (int j = 0; j < 3; ++j) {
                pp[j] = Lane2(Double2{p[2 * pair][j], p[2 * pair + 1][j]});
                nn[j] = Lane2(Double2{n[2 * pair][j], n[2 * pair + 1][j]});
            }
            const LaneVec3<Lane2> got = kernel.shade(pp, nn);
            for (int k = 0; k < 2; ++k)
                expect_same_bits({get(got[0], k), get(got[1], k), get(got[2], k)},
                                 want[2 * pair + k],
                                 "trial " + std::to_string(trial) + " two lanes, lane " +
                                     std::to_string(k));
        }
        // Four lanes (AVX2, through the renderer's own entry point).
        if (avx2) {
            glm::dvec3 got[4];
            pipeline::avx2::light_four(kernel, p, n, got);
            for (int k = 0; k < 4; ++k)
                expect_same_bits(got[k], want[k],
                                 "trial " + std::to_string(trial) + " four lanes, lane " +
                                     std::to_string(k));
            // Eight lanes: the four points, then the same in reverse order.
            glm::dvec3 p8[8], n8[8], got8[8];
            for (int k = 0; k < 4; ++k) {
                p8[k] = p8[7 - k] = p[k];
                n8[k] = n8[7 - k] = n[k];
            }
            pipeline::avx2::light_eight(kernel, p8, n8, got8);
            for (int k = 0; k < 8; ++k)
                expect_same_bits(got8[k], want[k < 4 ? k : 7 - k],
                                 "trial " + std::to_string(trial) + " eight lanes, lane " +
                                     std::to_string(k));
            // Sixteen lanes (the Phong queue's flush): the four points in four orders.
            glm::dvec3 p16[16], n16[16], got16[16];
            const auto point16 = [](int k) { return (k * 5 + k / 4) % 4; };
            for (int k = 0; k < 16; ++k) {
                p16[k] = p[point16(k)];
                n16[k] = n[point16(k)];
            }
            pipeline::avx2::light_sixteen(kernel, p16, n16, got16);
            for (int k = 0; k < 16; ++k)
                expect_same_bits(got16[k], want[point16(k)],
                                 "trial " + std::to_string(trial) + " sixteen lanes, lane " +
                                     std::to_string(k));
        }
    }
}

/// A random scene of several objects and materials that reaches every path of the renderer.
Scene random_scene(std::mt19937_64& rng, int i) {
    std::uniform_real_distribution<double> u(-1.0, 1.0), c(0.0, 1.0);
    Scene s;
    s.width = 23 + static_cast<int>(rng() % 120);
    s.height = 19 + static_cast<int>(rng() % 120);
    s.background = {0.1, 0.2, 0.3};
    s.camera.eye = {0.5 * u(rng), 0.5 * u(rng), 3.5 + u(rng)};
    s.camera.near = i % 4 == 0 ? 3.0 : 0.1;  // every fourth scene cuts faces at the near plane
    if (i % 3 == 0) {
        s.camera.projection = Projection::kParallel;
        s.camera.view_height = 3.0;
    }
    s.ambient = glm::dvec3(0.15);
    s.lights = {Light{LightType::kPoint, {3 * u(rng), 3 * u(rng), 4}, {}, {0.9, 0.8, 0.7}},
                Light{LightType::kDirectional, {}, {u(rng), u(rng), -1.0}, {0.3, 0.3, 0.4}}};
    s.attenuation = i % 2 == 1;
    s.attenuation_k = 0.5;
    for (int k = 0; k < 3; ++k) {
        Material m;
        m.ka = {c(rng), c(rng), c(rng)};
        m.kd = {c(rng), c(rng), c(rng)};
        m.ks = c(rng);
        m.shininess = k == 2 ? 12.5 : 8.0 * (k + 1);
        if (k == 1) m.w_curve = {{0.0, 0.05}, {60.0, 0.4}, {90.0, 1.0}};
        s.materials.push_back(m);
    }
    const auto place = [&](Mesh mesh, std::uint32_t material) {
        glm::dmat4 m = glm::translate(glm::dmat4(1.0), {u(rng), u(rng), 0.5 * u(rng)});
        m = glm::rotate(m, 3.0 * u(rng), glm::normalize(glm::dvec3(u(rng), u(rng), 1.0)));
        if (rng() % 5 == 0) m = glm::scale(m, {-1.0, 1.0, 1.0});  // mirrored: faces reversed
        s.objects.push_back(SceneObject{std::move(mesh), m, material});
    };
    place(sphere_mesh({0, 0, 0}, 0.8, 6 + static_cast<int>(rng() % 20)), 0);
    Mesh box = box_mesh({0, 0, 0}, {0.9, 0.6, 0.7});
    if (i % 2 == 0) box.normals.clear();  // derived normals
    place(std::move(box), 1);
    place(torus_mesh({0, 0, 0}, 0.7, 0.2, 12, 6), 2);
    // A 40-gon (more edges than the row walker takes) without normals.
    Mesh disc;
    std::vector<std::uint32_t> face;
    for (std::uint32_t k = 0; k < 40; ++k) {
        const double a = 2.0 * std::numbers::pi * k / 40.0;
        disc.positions.push_back({0.9 * std::cos(a), 0.9 * std::sin(a), -0.5});
        face.push_back(k);
    }
    disc.add_face(face);
    place(std::move(disc), 0);
    return s;
}

/// Renders `scene` with `o` on the SSE2 path and, where the CPU has it, the AVX2 path, and
/// expects the scalar path's bytes and pixel counts (`scalar`); `where` names the case.
void expect_other_paths_give(const Scene& scene, RenderOptions o, const RenderResult& scalar,
                             const std::string& where) {
    const bool avx2 = resolve_simd(Simd::kAvx2) == Simd::kAvx2;
    for (Simd simd : {Simd::kSse2, Simd::kAvx2}) {
        if (simd == Simd::kAvx2 && !avx2) continue;
        o.simd = simd;
        RunControl control;
        auto other = render(scene, o, control);
        ASSERT_TRUE(other.has_value());
        EXPECT_EQ(other->image.rgb, scalar.image.rgb)
            << where << " simd " << static_cast<int>(simd);
        EXPECT_EQ(other->stats.pixels_shaded, scalar.stats.pixels_shaded) << where;
        EXPECT_EQ(other->stats.pixels_filled, scalar.stats.pixels_filled) << where;
    }
}

TEST(SimdPaths, EveryWidthRendersTheSameBytes) {
    std::mt19937_64 rng(20261218);
    for (int i = 0; i < 24; ++i) {
        const Scene scene = random_scene(rng, i);
        for (Shading shading : {Shading::kFlat, Shading::kGouraud, Shading::kPhong}) {
            RenderOptions o;
            o.shading = shading;
            o.fill = i % 6 == 5 ? FaceFill::kSeed : FaceFill::kParity;
            o.connectivity = i % 12 == 5 ? 8 : 4;
            o.cull_backfaces = i % 4 != 1;
            o.gamma = i % 5 == 2 ? 2.2 : 1.0;
            o.threads = 1 + i % 2;
            RunControl control;
            o.simd = Simd::kScalar;
            auto scalar = render(scene, o, control);
            ASSERT_TRUE(scalar.has_value());
            ASSERT_GT(scalar->stats.pixels_shaded, 0) << "scene " << i;
            expect_other_paths_give(scene, o, *scalar,
                                    "scene " + std::to_string(i) + " shading " +
                                        std::to_string(static_cast<int>(shading)));
        }
    }
}

TEST(SimdPaths, AutoIsTheWidestThisCpuRuns) {
    const Simd widest = resolve_simd(Simd::kAvx2);
    EXPECT_TRUE(widest == Simd::kAvx2 || widest == Simd::kSse2);
    EXPECT_EQ(resolve_simd(Simd::kAuto), widest);
    EXPECT_EQ(resolve_simd(Simd::kSse2), Simd::kSse2);
    EXPECT_EQ(resolve_simd(Simd::kScalar), Simd::kScalar);
    EXPECT_EQ(widest == Simd::kAvx2, pipeline::avx2::kBuilt && pipeline::avx2::cpu_has_avx2());
}

/// The four-lane path walks Gouraud and flat triangles into a batch of rows and shades them
/// later (when it is full, before a face of another kind, at the band's end): the pixels must
/// still be written in scene order. Coplanar faces overlapping everywhere tie in depth, where
/// the earlier face keeps the pixel, so any change of order changes bytes: a fan of 24
/// triangles (tall enough that one band's rows fill the batch more than once) under quads
/// (never batched) and triangles of other materials, drawn in turns.
TEST(SimdPaths, BatchedRowsKeepTheFacesOrder) {
    Scene s;
    s.width = 101;  // not a multiple of four: the rows' last quads take the span loops
    s.height = 67;
    s.camera.projection = Projection::kParallel;
    s.camera.eye = {0.0, 0.0, 5.0};
    s.camera.view_height = 2.4;
    s.ambient = glm::dvec3(0.2);
    s.lights = {Light{LightType::kPoint, {1.0, 2.0, 6.0}, {}, {0.9, 0.9, 0.9}}};
    for (int k = 0; k < 4; ++k) {
        Material m;
        m.ka = glm::dvec3(0.2 * (k + 1));
        m.kd = {0.1 + 0.2 * k, 0.7 - 0.15 * k, 0.3};
        s.materials.push_back(m);
    }
    const auto add = [&](std::vector<glm::dvec3> corners, std::uint32_t material) {
        Mesh mesh;
        std::vector<std::uint32_t> face;
        for (const glm::dvec3& c : corners) {
            face.push_back(static_cast<std::uint32_t>(mesh.positions.size()));
            mesh.positions.push_back(c);
            // Gouraud: a colour gradient across each face.
            mesh.normals.push_back(glm::normalize(glm::dvec3(0.3 * c.x, 0.2 * c.y, 1.0)));
        }
        mesh.add_face(face);
        s.objects.push_back(SceneObject{std::move(mesh), glm::dmat4(1.0), material});
    };
    for (int t = 0; t < 24; ++t) {
        const double a = 0.26 * t;
        add({{-1.1, -1.1, 0.0}, {1.1, -1.0 + 0.05 * std::sin(a), 0.0},
             {0.2 * std::cos(a), 1.15, 0.0}},
            0);
        if (t % 6 == 2) add({{-0.9, -0.8, 0.0}, {0.8, -0.9, 0.0}, {0.9, 0.7, 0.0}, {-0.8, 0.9, 0.0}}, 1);
        if (t % 6 == 4) add({{-1.2, 0.0, 0.0}, {1.2, -0.1, 0.0}, {0.0, 1.2, 0.0}}, 2 + t % 2);
    }
    for (Shading shading : {Shading::kFlat, Shading::kGouraud}) {
        RenderOptions o;
        o.shading = shading;
        o.threads = 1;
        RunControl control;
        o.simd = Simd::kScalar;
        auto scalar = render(s, o, control);
        ASSERT_TRUE(scalar.has_value());
        // The first face covers the centre: its colour there, drawn alone.
        Scene first = s;
        first.objects.resize(1);
        auto alone = render(first, o, control);
        ASSERT_TRUE(alone.has_value());
        EXPECT_EQ(scalar->image.at(50, 33), alone->image.at(50, 33));
        expect_other_paths_give(s, o, *scalar,
                                "shading " + std::to_string(static_cast<int>(shading)));
    }
}

}  // namespace
/// Phong's span loops on rows whose interpolated normal vanishes at one pixel (a corner normal
/// and its opposite: at s = 1/2, pixel 5, a + s·(−2a) is exactly zero): the one-lane loop, the
/// two-lane queue and the four-lane queue (which renormalize in the flush) give the same bytes
/// and depths, with the row's own face normal at that pixel, over rows of 24 faces sharing
/// one queue (flushed when full and at the end) and pixels failing the depth test (pixel 4 among
/// them, so pixel 5 moves down in the queue).
TEST(SimdPaths, PhongQueuesTakeEachFacesNormalWhereTheNormalVanishes) {
    using namespace pipeline;
    Lighting lighting;
    lighting.ambient = glm::dvec3(0.1);
    lighting.eye = {0.0, 0.0, 5.0};
    lighting.lights = {Light{LightType::kPoint, {1.0, 2.0, 6.0}, {}, {1.0, 1.0, 1.0}}};
    finish_lighting(lighting);
    Material m;
    m.kd = {0.7, 0.4, 0.3};
    m.ks = 0.5;
    m.shininess = 32.0;
    const IlluminationKernel kernel(lighting, m);
    constexpr int kRows = 24, kWidth = 20, kX1 = 17;  // 17: a last group of one pixel
    static_assert(kRows * (kX1 - 3) > PhongQueue::kCapacity);  // the queue fills at least once
    const auto face_normal = [](int r) { return glm::normalize(glm::dvec3(0.3 * r, 1.0, 3.0)); };
    const auto attributes = [](int r, std::array<double, kMaxAttributes>& al,
                               std::array<double, kMaxAttributes>& da) {
        const glm::dvec3 n = glm::normalize(glm::dvec3(0.1 * r, 0.6, 0.8));
        al = {-1.0 + 0.1 * r, 0.2, 0.0, n.x, n.y, n.z};
        da = {2.0, 0.1, 0.0, -2.0 * n.x, -2.0 * n.y, -2.0 * n.z};
    };
    struct Target {
        std::vector<std::uint8_t> rgb = std::vector<std::uint8_t>(kRows * kWidth * 3, 7);
        std::vector<double> depth = std::vector<double>(kRows * kWidth, 1e9);
    };
    const auto row_of = [](Target& t, int r) {
        t.depth[static_cast<std::size_t>(r * kWidth + 2)] = -1.0;  // nearer than the face
        t.depth[static_cast<std::size_t>(r * kWidth + 4)] = -1.0;
        if (r % 3 == 0) t.depth[static_cast<std::size_t>(r * kWidth + 9)] = -1.0;
        return SpanRow{0, kX1, 1.5, 0.125, 0.0, 0.5, t.depth.data() + r * kWidth,
                       t.rgb.data() + r * kWidth * 3, 1.0};
    };
    // s = (i + 0.5 − 1.5)·1/8: pixel 0 clamped to 0, pixel 5 at s = 1/2, pixels 9.. at 1.
    Target one, two, four;
    PhongQueue q2, q4;
    for (int r = 0; r < kRows; ++r) {
        std::array<double, kMaxAttributes> al, da;
        attributes(r, al, da);
        phong_span<Lane1>(row_of(one, r), al, da, kernel, face_normal(r));
        phong_span_queued<Lane2>(row_of(two, r), al, da, kernel, face_normal(r), q2);
        if (resolve_simd(Simd::kAvx2) == Simd::kAvx2)
            avx2::phong_span4(row_of(four, r), al, da, kernel, face_normal(r), q4);
    }
    phong_flush<Lane2>(q2);
    EXPECT_EQ(two.rgb, one.rgb);
    EXPECT_EQ(two.depth, one.depth);
    if (resolve_simd(Simd::kAvx2) == Simd::kAvx2) {
        avx2::phong_flush4(q4);
        EXPECT_EQ(four.rgb, one.rgb);
        EXPECT_EQ(four.depth, one.depth);
    }
    // The pixel where the normal vanishes is lit with its face's normal (not the ambient term
    // alone), and the pixels behind the depth buffer keep their bytes.
    for (int r = 0; r < kRows; ++r) {
        std::array<double, kMaxAttributes> al, da;
        attributes(r, al, da);
        const glm::dvec3 p{al[0] + 0.5 * da[0], al[1] + 0.5 * da[1], al[2] + 0.5 * da[2]};
        const glm::dvec3 want = kernel(p, face_normal(r));
        ASSERT_NE(quantize(want.x, 1.0), quantize(lighting.ambient.x, 1.0));
        const std::uint8_t* px = one.rgb.data() + (r * kWidth + 5) * 3;
        EXPECT_EQ(px[0], quantize(want.x, 1.0)) << "row " << r;
        EXPECT_EQ(px[1], quantize(want.y, 1.0)) << "row " << r;
        EXPECT_EQ(px[2], quantize(want.z, 1.0)) << "row " << r;
        EXPECT_EQ(one.rgb[static_cast<std::size_t>((r * kWidth + 2) * 3)], 7);
    }
}

}  // namespace shadelab::core
