// POST /v1/compare's costs (Google Benchmark): the pixel comparison alone (core::compare_images)
// at 512^2 and 2048^2, with and without the aliasing tolerance, on a candidate where about 3 % of
// the pixels fail; and the whole request as a grading script sends it (prepare: base64 and PNG
// decoding of the candidate; run: the reference render of a 128x128 Phong sphere, the comparison
// and the diff PNG), the unit of work examples/grade.py queues per image.
#include <benchmark/benchmark.h>

#include <random>

#include "api/operation.h"
#include "api/png_codec.h"
#include "core/compare/image_compare.h"

namespace {

using namespace shadelab;

void bm_compare_pixels(benchmark::State& state) {
    const int n = static_cast<int>(state.range(0));
    core::Image8 reference(n, n);
    std::mt19937 rng(1);
    for (auto& b : reference.rgb) b = static_cast<std::uint8_t>(rng());
    core::Image8 candidate = reference;
    for (std::size_t i = 0; i < candidate.rgb.size(); i += 97) candidate.rgb[i] ^= 0x40;
    core::CompareOptions options;
    options.aliasing_tolerance = state.range(1) != 0;
    for (auto _ : state) benchmark::DoNotOptimize(core::compare_images(reference, candidate, options));
    state.SetItemsProcessed(state.iterations() * std::int64_t(n) * n);
}
BENCHMARK(bm_compare_pixels)
    ->ArgNames({"side", "tolerance"})
    ->Args({512, 0})
    ->Args({512, 1})
    ->Args({2048, 0})
    ->Args({2048, 1})
    ->Unit(benchmark::kMillisecond);

nlohmann::json sphere(const char* shading) {
    return {{"width", 128},
            {"height", 128},
            {"camera", {{"eye", {0, 0, 4}}, {"target", {0, 0, 0}}, {"up", {0, 1, 0}}}},
            {"lights", nlohmann::json::array(
                           {{{"type", "point"}, {"position", {3, 3, 5}}, {"intensity", {1, 1, 1}}}})},
            {"objects", nlohmann::json::array({{{"type", "sphere"}, {"segments", 16}}})},
            {"shading", shading}};
}

void bm_compare_request(benchmark::State& state) {
    // The candidate is the Gouraud image of the scene whose Phong render is the reference.
    auto candidate_task = api::prepare(api::Kind::kRender, sphere("gouraud"), api::Limits{});
    core::RunControl control;
    auto candidate = (*candidate_task)->run(control);
    const std::string png64 =
        api::base64_encode(api::encode_png(std::get<api::ImageOutput>(*candidate).image));
    const nlohmann::json body = {{"kind", "render"},
                                 {"request", sphere("phong")},
                                 {"candidate_png_base64", png64},
                                 {"aliasing_tolerance", true}};
    for (auto _ : state) {
        auto task = api::prepare(api::Kind::kCompare, body, api::Limits{});
        core::RunControl c;
        benchmark::DoNotOptimize((*task)->run(c));
    }
}
BENCHMARK(bm_compare_request)->Unit(benchmark::kMillisecond);

}  // namespace
