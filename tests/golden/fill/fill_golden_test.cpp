// Golden images of the fill examples (examples/fill/): each request runs through the same path as
// POST /v1/fill and must give exactly the committed picture. Fills are integer rasters with no
// floating-point shading, so the comparison is exact, pixel for pixel. The pixels themselves are
// held to independent references (even-odd oracle, BFS) in tests/core/raster and tests/api/fill;
// these images keep the README's pictures honest. Regenerate with SHADELAB_UPDATE_GOLDENS=1.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "api/json_parse.h"
#include "api/operation.h"
#include "api/png_codec.h"

namespace shadelab {
namespace {

namespace fs = std::filesystem;

const fs::path kExamples = fs::path(SHADELAB_SOURCE_DIR) / "examples" / "fill";

std::string read_file(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
}

class FillExample : public ::testing::TestWithParam<const char*> {};

TEST_P(FillExample, MatchesItsGoldenImage) {
    const std::string name = GetParam();
    auto body = api::parse_json_strict(read_file(kExamples / (name + ".json")));
    ASSERT_TRUE(body.has_value()) << name;
    auto task = api::prepare(api::Kind::kFill, *body, api::Limits{});
    ASSERT_TRUE(task.has_value()) << task.error().to_json().dump();
    core::RunControl control;
    auto out = (*task)->run(control);
    ASSERT_TRUE(out.has_value());
    const core::Image8& actual = std::get<api::ImageOutput>(*out).image;

    const fs::path golden = kExamples / (name + ".png");
    const char* update = std::getenv("SHADELAB_UPDATE_GOLDENS");
    if (update != nullptr && std::string(update) == "1") {
        const auto png = api::encode_png(actual);
        std::ofstream(golden, std::ios::binary)
            .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
        GTEST_SKIP() << "updated " << golden;
    }
    const std::string bytes = read_file(golden);
    auto expected = api::decode_png(
        std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), api::Limits{},
        "/golden");
    ASSERT_TRUE(expected.has_value()) << golden;
    ASSERT_EQ(expected->width, actual.width);
    ASSERT_EQ(expected->height, actual.height);
    std::size_t differing = 0;
    for (std::size_t i = 0; i < actual.rgb.size(); ++i) differing += actual.rgb[i] != expected->rgb[i];
    EXPECT_EQ(differing, 0u) << name << ": channel values differ from " << golden;
}

INSTANTIATE_TEST_SUITE_P(Examples, FillExample,
                         ::testing::Values("triangle", "star_with_hole", "seed_order_stack",
                                           "seed_order_span", "image_seeds"));

}  // namespace
}  // namespace shadelab
