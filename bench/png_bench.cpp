/// \file
/// PNG encoding of a 1024 x 1024 image in memory, over DEFLATE levels and PNG row filters, to
/// choose api::PngOptions' default. Two images: a fill result (flat colours, what most fill
/// responses look like) and a shaded gradient (a render's smooth shading).
///
/// Each configuration runs twice: `/shadelab` is api::encode_png (the chunks written directly,
/// libdeflate), `/oiio_zlib` the encoder it replaced (OpenImageIO's PNG writer: libpng and zlib at
/// the same level, the same filter on every row), so `bench/pair_ratios.py FILE oiio_zlib` gives
/// the ratio of the two from one run.

#include <benchmark/benchmark.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "api/png_codec.h"
#include "bench/oiio_png.h"
#include "core/common/thread_pool.h"
#include "core/raster/parity_fill.h"

namespace {

using shadelab::api::PngFilter;
using shadelab::core::Image8;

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

}  // namespace

namespace shadelab::bench {

/// The encoder api::encode_png replaced: OpenImageIO's PNG writer into memory (libpng, zlib at
/// `level`, one filter for every row; `png_filter_bit` is libpng's PNG_FILTER_* bit).
std::vector<unsigned char> encode_png_oiio(const core::Image8& image, int level, int png_filter_bit) {
    namespace OIIO = OIIO_NAMESPACE;
    std::vector<unsigned char> buffer;
    OIIO::Filesystem::IOVecOutput proxy(buffer);
    OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("png:compressionLevel", level);
    spec.attribute("png:filter", png_filter_bit);
    auto out = OIIO::ImageOutput::create("png");
    if (!out) return {};
    out->set_ioproxy(&proxy);
    if (!out->open("memory.png", spec)) return {};
    out->write_image(OIIO::TypeDesc::UINT8, image.rgb.data());
    out->close();
    return buffer;
}

/// libpng's PNG_FILTER_* bit of a filter type (png.h: NONE 0x08, SUB 0x10, UP 0x20, AVG 0x40,
/// PAETH 0x80), so this file needs no libpng header.
int libpng_filter_bit(PngFilter f) { return 0x08 << static_cast<int>(f); }

}  // namespace shadelab::bench

namespace {

const Image8& image_of(int which) {
    static const Image8 fill = fill_image(), shaded = shaded_image();
    return which == 0 ? fill : shaded;
}

/// api::encode_png at `level` with `filter`; level 1's bands on the calling thread, or on a pool
/// of `threads` when > 0.
void png_shadelab(benchmark::State& state, int which, int level, PngFilter filter, int threads) {
    const Image8& img = image_of(which);
    std::optional<shadelab::core::ThreadPool> pool;
    if (threads > 0) pool.emplace(static_cast<std::size_t>(threads));
    std::size_t bytes = 0;
    for (auto _ : state) {
        bytes = shadelab::api::encode_png(img, {level, filter}, pool ? &*pool : nullptr).size();
        benchmark::DoNotOptimize(bytes);
    }
    state.counters["bytes"] = static_cast<double>(bytes);
}

void png_oiio(benchmark::State& state, int which, int level, PngFilter filter) {
    const Image8& img = image_of(which);
    std::size_t bytes = 0;
    for (auto _ : state) {
        bytes = shadelab::bench::encode_png_oiio(img, level, shadelab::bench::libpng_filter_bit(filter))
                    .size();
        benchmark::DoNotOptimize(bytes);
    }
    state.counters["bytes"] = static_cast<double>(bytes);
}

int register_png() {
    constexpr const char* kImages[] = {"fill", "shaded"};
    constexpr const char* kFilters[] = {"none", "sub", "up", "average", "paeth"};
    for (int which : {0, 1})
        for (int level : {0, 1, 3, 6, 9})
            for (int f = 0; f < 5; ++f) {
                const std::string head = std::string("png_encode_1024/") + kImages[which] +
                                         "/level:" + std::to_string(level) + "/filter:" + kFilters[f];
                const auto filter = static_cast<PngFilter>(f);
                benchmark::RegisterBenchmark((head + "/shadelab").c_str(), png_shadelab, which, level,
                                             filter, 0)
                    ->Unit(benchmark::kMillisecond);
                // Level 1's bands on two workers (wall time: the caller waits for them).
                if (level == 1)
                    benchmark::RegisterBenchmark((head + "/shadelab_2t").c_str(), png_shadelab,
                                                 which, level, filter, 2)
                        ->Unit(benchmark::kMillisecond)
                        ->UseRealTime();
                benchmark::RegisterBenchmark((head + "/oiio_zlib").c_str(), png_oiio, which, level,
                                             filter)
                    ->Unit(benchmark::kMillisecond);
            }
    return 0;
}

const int kPngRegistered = register_png();

}  // namespace
