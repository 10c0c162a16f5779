#include "api/json_parse.h"

#include <gtest/gtest.h>

#include <string>

namespace shadelab::api {
namespace {

TEST(ParseJsonStrict, AcceptsOrdinaryJson) {
    auto j = parse_json_strict(R"({"a": [1, 2, {"b": null}], "c": "x"})");
    ASSERT_TRUE(j.has_value());
    EXPECT_EQ((*j)["a"][1], 2);
}

TEST(ParseJsonStrict, MalformedIs400) {
    for (const char* text : {"", "{", "{\"a\":}", "[1,]", "{'a':1}", "nul", "{\"a\":1} x",
                             "/* c */ {}"}) {
        auto j = parse_json_strict(text);
        ASSERT_FALSE(j.has_value()) << text;
        EXPECT_EQ(j.error().status, 400) << text;
    }
}

TEST(ParseJsonStrict, DuplicateKeyIs400WithPointer) {
    auto j = parse_json_strict(R"({"shapes": [{"color": [1,0,0], "color": [0,1,0]}]})");
    ASSERT_FALSE(j.has_value());
    EXPECT_EQ(j.error().status, 400);
    ASSERT_EQ(j.error().errors.size(), 1u);
    EXPECT_EQ(j.error().errors[0].pointer, "/shapes/0/color");
}

TEST(ParseJsonStrict, SameKeyInSiblingObjectsIsFine) {
    EXPECT_TRUE(parse_json_strict(R"([{"a":1},{"a":2}])").has_value());
}

TEST(ParseJsonStrict, DepthLimitCountsTopLevelAsOne) {
    auto nested = [](int levels) {
        return std::string(static_cast<std::size_t>(levels), '[') +
               std::string(static_cast<std::size_t>(levels), ']');
    };
    EXPECT_TRUE(parse_json_strict(nested(64)).has_value());
    auto deep = parse_json_strict(nested(65));
    ASSERT_FALSE(deep.has_value());
    EXPECT_EQ(deep.error().status, 400);
    // A hostile million-level document is refused without building it.
    auto hostile = parse_json_strict(nested(1'000'000));
    ASSERT_FALSE(hostile.has_value());
    EXPECT_EQ(hostile.error().status, 400);
}

TEST(ParseJsonStrict, InvalidUtf8Is400) {
    const std::string bad = std::string("{\"a\": \"") + char(0xC3) + char(0x28) + "\"}";
    auto j = parse_json_strict(bad);
    ASSERT_FALSE(j.has_value());
    EXPECT_EQ(j.error().status, 400);
}

TEST(ParseJsonStrict, HugeNumberIs400) {
    auto j = parse_json_strict(R"({"width": 1e999})");
    ASSERT_FALSE(j.has_value());
    EXPECT_EQ(j.error().status, 400);
}

}  // namespace
}  // namespace shadelab::api
