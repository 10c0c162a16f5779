// SHADELAB_DCHECK (core/common/check.h): compiled in wherever NDEBUG is not defined (Debug, and
// so the sanitizer trees of CMakePresets.json, asan-ubsan and tsan), compiled out in Release.
#include "core/common/check.h"

#include <gtest/gtest.h>

namespace shadelab {
namespace {

#ifndef NDEBUG
TEST(DcheckDeathTest, AFailedCheckAbortsNamingItsCondition) {
    GTEST_FLAG_SET(death_test_style, "threadsafe");  // re-executes: safe under the sanitizers
    EXPECT_DEATH(SHADELAB_DCHECK(1 + 1 == 3), "DCHECK failed: 1 \\+ 1 == 3");
    SHADELAB_DCHECK(1 + 1 == 2);  // a check that holds costs nothing more
}
#else
TEST(DcheckDeathTest, AFailedCheckAbortsNamingItsCondition) {
    int evaluated = 0;
    SHADELAB_DCHECK(++evaluated == 5);  // compiled out: not even evaluated
    EXPECT_EQ(evaluated, 0);
}
#endif

}  // namespace
}  // namespace shadelab
