/// \file
/// Fill workloads at 4096 x 4096 (issue "Area filling"): parity fill of a 5-point star, of a
/// random 1,000-vertex polygon and of 10,000 small triangles; seed fill of an open bordered area,
/// of a spiral with 1-pixel walls and of 1-pixel-wide vertical corridors, 4- and 8-connected,
/// span fill vs the lecture's pixel stack. With OpenCV, the same workloads through cv::fillPoly
/// and cv::floodFill: each pair is named `<workload>/shadelab` and `<workload>/opencv` (seed
/// fills: `/span`, `/stack` and `/opencv`) so a script can pair them from the JSON output.

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

#include "core/image/image.h"
#include "core/raster/parity_fill.h"
#include "core/raster/region_mask.h"
#include "core/raster/seed_fill.h"

#ifdef SHADELAB_BENCH_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#endif

namespace {

using shadelab::core::Contour;
using shadelab::core::RegionMask;

constexpr int kSize = 4096;
constexpr shadelab::core::Rgb8 kColor{200, 30, 60};

/// Paints spans into an RGB image: what a fill request does.
class PaintSink : public shadelab::core::SpanSink {
  public:
    explicit PaintSink(shadelab::core::Image8& image) : image_(image) {}
    void span(int y, int x0, int x1) override { image_.fill_span(y, x0, x1, kColor); }

  private:
    shadelab::core::Image8& image_;
};

// ---- Workload geometry (integer vertices so both libraries fill the same polygon) -----------

std::vector<Contour> star() {
    Contour c;
    for (int k = 0; k < 5; ++k) {
        const double a = -std::numbers::pi / 2 + k * 4 * std::numbers::pi / 5;
        c.push_back({std::round(2048 + 2000 * std::cos(a)), std::round(2048 + 2000 * std::sin(a))});
    }
    return {c};
}

std::vector<Contour> random_polygon() {
    std::mt19937 rng(1000);
    std::uniform_int_distribution<int> u(0, kSize - 1);
    Contour c;
    for (int k = 0; k < 1000; ++k) c.push_back({double(u(rng)), double(u(rng))});
    return {c};
}

std::vector<std::vector<Contour>> small_triangles() {
    std::mt19937 rng(10000);
    std::uniform_int_distribution<int> pos(0, kSize - 33), off(0, 32);
    std::vector<std::vector<Contour>> out;
    for (int k = 0; k < 10000; ++k) {
        const int x = pos(rng), y = pos(rng);
        out.push_back({Contour{{double(x + off(rng)), double(y + off(rng))},
                               {double(x + off(rng)), double(y + off(rng))},
                               {double(x + off(rng)), double(y + off(rng))}}});
    }
    return out;
}

void parity_one(benchmark::State& state, const std::vector<Contour>& shape) {
    shadelab::core::Image8 image(kSize, kSize, {255, 255, 255});
    PaintSink sink(image);
    std::int64_t pixels = 0;
    for (auto _ : state) {
        pixels = shadelab::core::parity_fill(shape, kSize, kSize, sink).pixels;
        benchmark::DoNotOptimize(image.rgb.data());
    }
    state.counters["pixels"] = static_cast<double>(pixels);
}

void BM_ParityStar(benchmark::State& state) { parity_one(state, star()); }
void BM_ParityRandom1000(benchmark::State& state) { parity_one(state, random_polygon()); }
void BM_ParityTriangles10k(benchmark::State& state) {
    const auto tris = small_triangles();
    shadelab::core::Image8 image(kSize, kSize, {255, 255, 255});
    PaintSink sink(image);
    for (auto _ : state) {
        for (const auto& t : tris) shadelab::core::parity_fill(t, kSize, kSize, sink);
        benchmark::DoNotOptimize(image.rgb.data());
    }
}
BENCHMARK(BM_ParityStar)->Name("parity_star/shadelab")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParityRandom1000)->Name("parity_random1000/shadelab")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParityTriangles10k)
    ->Name("parity_triangles10k/shadelab")
    ->Unit(benchmark::kMillisecond);

// ---- Seed fill rasters: 1 = open, 0 = wall -------------------------------------------------

/// An open area inside a 1-pixel frame.
RegionMask open_area() {
    RegionMask m(kSize, kSize, RegionMask::kOpen);
    for (int i = 0; i < kSize; ++i) {
        m.set(i, 0, RegionMask::kBlocked);
        m.set(i, kSize - 1, RegionMask::kBlocked);
        m.set(0, i, RegionMask::kBlocked);
        m.set(kSize - 1, i, RegionMask::kBlocked);
    }
    return m;
}

/// A square spiral with 1-pixel walls and 1-pixel corridors: one long corridor.
RegionMask spiral() {
    RegionMask m(kSize, kSize, RegionMask::kOpen);
    int x0 = 0, y0 = 0, x1 = kSize - 1, y1 = kSize - 1;
    while (x0 <= x1 && y0 <= y1) {
        for (int x = x0; x <= x1; ++x) m.set(x, y0, RegionMask::kBlocked);
        for (int y = y0; y <= y1; ++y) m.set(x1, y, RegionMask::kBlocked);
        for (int x = x0; x <= x1; ++x) m.set(x, y1, RegionMask::kBlocked);
        for (int y = y0 + 2; y <= y1; ++y) m.set(x0, y, RegionMask::kBlocked);
        if (y0 + 2 <= y1 && x0 + 1 <= x1) m.set(x0 + 1, y0 + 2, RegionMask::kBlocked);
        x0 += 2;
        y0 += 2;
        x1 -= 2;
        y1 -= 2;
    }
    return m;
}
constexpr int kSpiralSeedX = 1, kSpiralSeedY = 1;

/// 1-pixel vertical corridors (odd columns) joined alternately at the top and the bottom: a
/// serpentine in which nearly every span is one pixel wide.
RegionMask corridors() {
    RegionMask m(kSize, kSize, RegionMask::kBlocked);
    for (int x = 1; x < kSize - 1; x += 2)
        for (int y = 1; y < kSize - 1; ++y) m.set(x, y, RegionMask::kOpen);
    for (int x = 2, k = 0; x < kSize - 2; x += 2, ++k)
        m.set(x, k % 2 ? kSize - 2 : 1, RegionMask::kOpen);
    return m;
}

struct SeedCase {
    RegionMask (*make)();
    int seed_x, seed_y;
};
const SeedCase kOpen{open_area, kSize / 2, kSize / 2};
const SeedCase kSpiral{spiral, kSpiralSeedX, kSpiralSeedY};
const SeedCase kCorridors{corridors, 1, 1};

void seed_core(benchmark::State& state, const SeedCase& c, int conn,
               shadelab::core::SeedFillMethod method) {
    const RegionMask base = c.make();
    RegionMask work = base;
    shadelab::core::SeedFillStats st;
    for (auto _ : state) {
        state.PauseTiming();
        std::memcpy(work.cells.data(), base.cells.data(), base.cells.size());
        state.ResumeTiming();
        st = *shadelab::core::seed_fill(
            work, {c.seed_x, c.seed_y},
            {conn == 8 ? shadelab::core::Connectivity::k8 : shadelab::core::Connectivity::k4,
             method});
        benchmark::DoNotOptimize(work.cells.data());
    }
    state.counters["pixels"] = static_cast<double>(st.pixels);
    state.counters["largest_stack"] = static_cast<double>(st.largest_stack);
}

#define SEED_BENCH(workload, kase, conn)                           \
    BENCHMARK_CAPTURE(seed_core, workload##_span, kase, conn,      \
                      shadelab::core::SeedFillMethod::kSpan)       \
        ->Name(#workload "_" #conn "/span")                        \
        ->Unit(benchmark::kMillisecond);                           \
    BENCHMARK_CAPTURE(seed_core, workload##_stack, kase, conn,     \
                      shadelab::core::SeedFillMethod::kPixelStack) \
        ->Name(#workload "_" #conn "/stack")                       \
        ->Unit(benchmark::kMillisecond);

SEED_BENCH(seed_open, kOpen, 4)
SEED_BENCH(seed_open, kOpen, 8)
SEED_BENCH(seed_spiral, kSpiral, 4)
SEED_BENCH(seed_spiral, kSpiral, 8)
SEED_BENCH(seed_corridors, kCorridors, 4)
SEED_BENCH(seed_corridors, kCorridors, 8)

#ifdef SHADELAB_BENCH_OPENCV

std::vector<std::vector<cv::Point>> to_cv(const std::vector<Contour>& shape) {
    std::vector<std::vector<cv::Point>> out;
    for (const Contour& c : shape) {
        std::vector<cv::Point> p;
        for (const auto& v : c) p.emplace_back(static_cast<int>(v.x), static_cast<int>(v.y));
        out.push_back(std::move(p));
    }
    return out;
}

void cv_parity_one(benchmark::State& state, const std::vector<Contour>& shape) {
    cv::Mat image(kSize, kSize, CV_8UC3, cv::Scalar(255, 255, 255));
    const auto pts = to_cv(shape);
    for (auto _ : state) {
        cv::fillPoly(image, pts, cv::Scalar(kColor[2], kColor[1], kColor[0]));
        benchmark::DoNotOptimize(image.data);
    }
}
void BM_CvParityStar(benchmark::State& state) { cv_parity_one(state, star()); }
void BM_CvParityRandom1000(benchmark::State& state) { cv_parity_one(state, random_polygon()); }
void BM_CvParityTriangles10k(benchmark::State& state) {
    std::vector<std::vector<std::vector<cv::Point>>> tris;
    for (const auto& t : small_triangles()) tris.push_back(to_cv(t));
    cv::Mat image(kSize, kSize, CV_8UC3, cv::Scalar(255, 255, 255));
    for (auto _ : state) {
        for (const auto& t : tris)
            cv::fillPoly(image, t, cv::Scalar(kColor[2], kColor[1], kColor[0]));
        benchmark::DoNotOptimize(image.data);
    }
}
BENCHMARK(BM_CvParityStar)->Name("parity_star/opencv")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CvParityRandom1000)->Name("parity_random1000/opencv")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CvParityTriangles10k)
    ->Name("parity_triangles10k/opencv")
    ->Unit(benchmark::kMillisecond);

/// cv::floodFill on the same raster as a 1-byte image (open 1, wall 0), repainting to 2 with
/// zero tolerance: the same component as the region fill.
void seed_cv(benchmark::State& state, const SeedCase& c, int conn) {
    const RegionMask base = c.make();
    cv::Mat ref(kSize, kSize, CV_8UC1, const_cast<std::uint8_t*>(base.cells.data()));
    cv::Mat work = ref.clone();
    int pixels = 0;
    for (auto _ : state) {
        state.PauseTiming();
        ref.copyTo(work);
        state.ResumeTiming();
        pixels = cv::floodFill(work, cv::Point(c.seed_x, c.seed_y), cv::Scalar(2), nullptr,
                               cv::Scalar(0), cv::Scalar(0), conn);
        benchmark::DoNotOptimize(work.data);
    }
    state.counters["pixels"] = pixels;
}
#define SEED_CV(workload, kase, conn)                     \
    BENCHMARK_CAPTURE(seed_cv, workload##_cv, kase, conn) \
        ->Name(#workload "_" #conn "/opencv")             \
        ->Unit(benchmark::kMillisecond);
SEED_CV(seed_open, kOpen, 4)
SEED_CV(seed_open, kOpen, 8)
SEED_CV(seed_spiral, kSpiral, 4)
SEED_CV(seed_spiral, kSpiral, 8)
SEED_CV(seed_corridors, kCorridors, 4)
SEED_CV(seed_corridors, kCorridors, 8)

#endif  // SHADELAB_BENCH_OPENCV

}  // namespace
