/// \file
/// PNG encoding of a 1024 x 1024 image through OpenImageIO in memory, over zlib levels and
/// libpng filters, to choose api::PngOptions' default. Two images: a fill result (flat colours,
/// what most responses look like) and a shaded gradient (a render's smooth shading).

#include <benchmark/benchmark.h>

#include <cmath>

#include "api/png_codec.h"
#include "core/raster/parity_fill.h"

namespace {

using shadelab::core::Image8;

// libpng's PNG_FILTER_* bits (png.h), so this file needs no libpng header.
constexpr int kFilterNone = 0x08, kFilterSub = 0x10, kFilterUp = 0x20, kFilterPaeth = 0x80;

Image8 fill_image() {
    Image8 img(1024, 1024, {255, 255, 255});
    struct Sink : shadelab::core::SpanSink {
        Image8& im;
        explicit Sink(Image8& i) : im(i) {}
        void span(int y, int x0, int x1) override { im.fill_span(y, x0, x1, {30, 90, 220}); }
    } sink(img);
    shadelab::core::Contour star;
    for (int k = 0; k < 5; ++k) {
        const double a = -1.5707963 + k * 4 * 3.14159265 / 5;
        star.push_back({512 + 480 * std::cos(a), 512 + 480 * std::sin(a)});
    }
    shadelab::core::parity_fill(std::vector<shadelab::core::Contour>{star}, 1024, 1024, sink);
    return img;
}

Image8 shaded_image() {
    Image8 img(1024, 1024);
    for (int y = 0; y < 1024; ++y)
        for (int x = 0; x < 1024; ++x) {
            const double dx = (x - 512) / 400.0, dy = (y - 512) / 400.0;
            const double r2 = dx * dx + dy * dy;
            const double v =
                r2 < 1 ? 0.1 + 0.9 * std::sqrt(1 - r2) * (0.6 - 0.4 * dx - 0.3 * dy) : 0;
            img.set(x, y,
                    {shadelab::core::quantize(v), shadelab::core::quantize(v * 0.5),
                     shadelab::core::quantize(v * 0.2)});
        }
    return img;
}

void png(benchmark::State& state, int which) {
    const Image8 img = which == 0 ? fill_image() : shaded_image();
    const shadelab::api::PngOptions opt{static_cast<int>(state.range(0)),
                                        static_cast<int>(state.range(1))};
    std::size_t bytes = 0;
    for (auto _ : state) {
        bytes = shadelab::api::encode_png(img, opt).size();
        benchmark::DoNotOptimize(bytes);
    }
    state.counters["bytes"] = static_cast<double>(bytes);
}

void args(benchmark::internal::Benchmark* b) {
    b->ArgNames({"level", "filter"});
    for (int level : {0, 1, 3, 6, 9})
        for (int filter : {0, kFilterNone, kFilterSub, kFilterUp, kFilterPaeth})
            b->Args({level, filter});
    b->Unit(benchmark::kMillisecond);
}
BENCHMARK_CAPTURE(png, fill, 0)->Name("png_encode_1024/fill")->Apply(args);
BENCHMARK_CAPTURE(png, shaded, 1)->Name("png_encode_1024/shaded")->Apply(args);

}  // namespace
