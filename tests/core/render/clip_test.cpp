// Near/far clipping in clip space: cut where the plane crosses, attributes linear.
#include "core/render/clip.h"

#include <gtest/gtest.h>

namespace shadelab::core {
namespace {

ClipVertex v(double x, double y, double z, double w, double a) {
    ClipVertex c;
    c.clip = {x, y, z, w};
    c.attr[0] = a;
    return c;
}

TEST(Clip, InsideIsUntouched) {
    std::vector<ClipVertex> p = {v(0, 0, 0, 1, 0), v(1, 0, 0.5, 1, 1), v(0, 1, -0.5, 1, 2)};
    EXPECT_TRUE(inside_near_far(p));
}

TEST(Clip, TriangleCrossingNearBecomesAQuad) {
    // One vertex behind the near plane (z + w < 0).
    std::vector<ClipVertex> p = {v(0, 0, 0, 1, 0), v(1, 0, 0, 1, 1), v(0, 0, -3, 1, 4)};
    ASSERT_FALSE(inside_near_far(p));
    std::vector<ClipVertex> scratch;
    clip_near_far(p, 1, scratch);
    ASSERT_EQ(p.size(), 4u);
    for (const ClipVertex& c : p) {
        EXPECT_GE(c.clip.z + c.clip.w, -1e-12);
        EXPECT_GE(c.clip.w - c.clip.z, -1e-12);
    }
    // Cut on the edge (1,0,0,1)->(0,0,-3,1) at t = 1/3: z = -1, attr 1 + (4 - 1)/3 = 2.
    bool found = false;
    for (const ClipVertex& c : p)
        if (std::abs(c.clip.z + 1) < 1e-12 && std::abs(c.clip.x - 2.0 / 3.0) < 1e-12) {
            found = true;
            EXPECT_NEAR(c.attr[0], 2.0, 1e-12);
        }
    EXPECT_TRUE(found);
}

TEST(Clip, FaceEntirelyBehindIsEmpty) {
    std::vector<ClipVertex> p = {v(0, 0, -2, 1, 0), v(1, 0, -2, 1, 0), v(0, 1, -3, 1, 0)};
    std::vector<ClipVertex> scratch;
    clip_near_far(p, 0, scratch);
    EXPECT_LT(p.size(), 3u);
}

TEST(Clip, FaceSpanningBothPlanesIsCutTwice) {
    std::vector<ClipVertex> p = {v(0, 0, -5, 1, 0), v(1, 0, 5, 1, 0), v(0, 1, 0, 1, 0)};
    std::vector<ClipVertex> scratch;
    clip_near_far(p, 0, scratch);
    EXPECT_EQ(p.size(), 5u);
    for (const ClipVertex& c : p) EXPECT_LE(std::abs(c.clip.z), 1.0 + 1e-12);
}

}  // namespace
}  // namespace shadelab::core
