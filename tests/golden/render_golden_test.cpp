// Golden images of the lecture's pictures (examples/render/): each request is rendered through
// api::prepare + Task::run, the path of POST /v1/render, and must give exactly the committed
// picture (the renderer is deterministic: the same bytes on every thread count and SIMD path).
// The pixels themselves are held to the lecture's formulas in tests/core/render and
// tests/core/shading; these images keep the README's pictures honest.
#include <gtest/gtest.h>

#include "tests/golden/golden.h"

namespace shadelab {
namespace {

class RenderExample : public ::testing::TestWithParam<const char*> {};

TEST_P(RenderExample, MatchesItsGoldenImage) {
    const std::string name = GetParam();
    golden::expect_golden("render", name, golden::run_example(api::Kind::kRender, "render", name));
}

INSTANTIATE_TEST_SUITE_P(
    Lecture, RenderExample,
    ::testing::Values("sphere_flat", "sphere_gouraud", "sphere_phong", "mach_bands",
                      "specular_n1", "specular_n10", "specular_n50", "specular_n200", "w_mirror",
                      "w_shiny", "w_dull", "attenuation_off_perspective",
                      "attenuation_on_perspective", "attenuation_off_parallel",
                      "attenuation_on_parallel"));

TEST(MachBands, TheMiddleRowIsAStaircaseOfTenStrips) {
    // Flat shading gives each strip one intensity: along the middle row the values change only
    // at the strip edges (9 inner steps, and the background at either end when it shows). The
    // light and dark bands the eye sees at each step (the Mach effect) are not in the data;
    // examples/render/mach_bands_profile.png plots this row (scripts/make-plots.sh).
    const core::Image8 bands = golden::run_example(api::Kind::kRender, "render", "mach_bands");
    ASSERT_EQ(bands.width, 256);
    const int row = bands.height / 2;
    int steps = 0;
    for (int x = 1; x < bands.width; ++x) steps += bands.at(x, row) != bands.at(x - 1, row);
    EXPECT_GE(steps, 9);
    EXPECT_LE(steps, 11);
}

}  // namespace
}  // namespace shadelab
