// Golden images of the fill examples (examples/fill/): each request runs through the same path as
// POST /v1/fill and must give exactly the committed picture. The pixels themselves are held to
// independent references (even-odd oracle, BFS) in tests/core/raster and tests/api/fill; these
// images keep the README's pictures honest.
#include <gtest/gtest.h>

#include "tests/golden/golden.h"

namespace shadelab {
namespace {

class FillExample : public ::testing::TestWithParam<const char*> {};

TEST_P(FillExample, MatchesItsGoldenImage) {
    const std::string name = GetParam();
    golden::expect_golden("fill", name, golden::run_example(api::Kind::kFill, "fill", name));
}

INSTANTIATE_TEST_SUITE_P(Examples, FillExample,
                         ::testing::Values("triangle", "star_with_hole", "seed_order_stack",
                                           "seed_order_span", "image_seeds"));

}  // namespace
}  // namespace shadelab
