// The renderer's benchmarks (Google Benchmark): a 1024x1024 frame of a UV sphere of about 20k and
// 200k triangles, one point light, ambient + diffuse + specular (n = 32), flat / Gouraud / Phong,
// on 1 and 2 threads; and the PNG encoding of such a frame. Names pair with a reference
// renderer's as `gouraud_200k_t2/shadelab` (see examples/render/README.md for the figures).
#include <benchmark/benchmark.h>

#include <string>

#include "api/png_codec.h"
#include "core/common/run_control.h"
#include "core/geometry/mesh.h"
#include "core/geometry/primitives.h"
#include "core/render/renderer.h"

namespace {

using namespace shadelab;

/// The benchmark scene: a triangulated UV sphere filling most of a 1024x1024 frame.
core::Scene sphere_scene(int segments) {
    core::Scene scene;
    scene.width = scene.height = 1024;
    scene.camera.eye = {0, 0, 3};
    scene.camera.fov_y_rad = 45.0 * 3.14159265358979323846 / 180.0;
    scene.ambient = glm::dvec3(0.1);
    scene.lights = {core::Light{core::LightType::kPoint, {3, 4, 5}, {}, {1, 1, 1}}};
    core::Material m;
    m.ka = glm::dvec3(1.0);
    m.kd = {0.7, 0.4, 0.3};
    m.ks = 0.5;
    m.shininess = 32;
    scene.materials = {m};
    scene.objects = {core::SceneObject{
        core::triangulate_fan(core::sphere_mesh({0, 0, 0}, 1.0, segments)), glm::dmat4(1.0), 0}};
    return scene;
}

void bm_render(benchmark::State& state, int segments, core::Shading shading, int threads) {
    const core::Scene scene = sphere_scene(segments);
    core::RenderOptions options;
    options.shading = shading;
    options.threads = threads;
    std::int64_t pixels = 0;
    for (auto _ : state) {
        core::RunControl control;
        auto r = core::render(scene, options, control);
        if (!r) {
            state.SkipWithError("render failed");
            return;
        }
        pixels = r->stats.pixels_shaded;
        benchmark::DoNotOptimize(r->image.rgb.data());
    }
    state.counters["triangles"] = static_cast<double>(scene.objects[0].mesh.face_count());
    state.counters["pixels_shaded"] = static_cast<double>(pixels);
}

void bm_png(benchmark::State& state) {
    const core::Scene scene = sphere_scene(142);
    core::RunControl control;
    auto r = core::render(scene, {}, control);
    for (auto _ : state) {
        auto png = api::encode_png(r->image);
        benchmark::DoNotOptimize(png.data());
        state.counters["bytes"] = static_cast<double>(png.size());
    }
}

/// Segments giving about 20k and 200k triangles (segments^2 - segments after triangulation).
constexpr struct {
    const char* name;
    int segments;
} kSizes[] = {{"20k", 142}, {"200k", 448}};

constexpr struct {
    const char* name;
    core::Shading shading;
} kShadings[] = {{"flat", core::Shading::kFlat},
                 {"gouraud", core::Shading::kGouraud},
                 {"phong", core::Shading::kPhong}};

int register_all() {
    for (const auto& size : kSizes)
        for (const auto& shading : kShadings)
            for (int threads : {1, 2}) {
                const std::string name = std::string(shading.name) + "_" + size.name + "_t" +
                                         std::to_string(threads) + "/shadelab";
                benchmark::RegisterBenchmark(name.c_str(), bm_render, size.segments, shading.shading,
                                             threads)
                    ->Unit(benchmark::kMillisecond)
                    ->UseRealTime();
            }
    benchmark::RegisterBenchmark("png_encode_1024/shadelab", bm_png)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    return 0;
}

const int kRegistered = register_all();

}  // namespace

BENCHMARK_MAIN();
