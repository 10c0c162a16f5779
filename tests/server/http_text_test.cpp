// The HTTP text helpers: query decoding, Accept negotiation, Content-Type, If-None-Match.
#include "server/http_text.h"

#include <gtest/gtest.h>

namespace shadelab::server {
namespace {

TEST(ParseQuery, DecodesPercentAndPlus) {
    std::map<std::string, std::string> q;
    std::string bad;
    ASSERT_TRUE(parse_query("variant=1&name=a%20b+c&empty=&flag", q, bad));
    EXPECT_EQ(q["variant"], "1");
    EXPECT_EQ(q["name"], "a b c");
    EXPECT_EQ(q["empty"], "");
    EXPECT_EQ(q["flag"], "");
}

TEST(ParseQuery, RefusesBadEscapesAndRepeats) {
    std::map<std::string, std::string> q;
    std::string bad;
    EXPECT_FALSE(parse_query("a=%4", q, bad));
    EXPECT_FALSE(parse_query("a=%zz", q, bad));
    EXPECT_FALSE(parse_query("a=%", q, bad));
    EXPECT_FALSE(parse_query("a=1&a=2", q, bad));
    EXPECT_NE(bad.find("'a'"), std::string::npos);
}

TEST(NegotiateImage, FollowsQualityAndSpecificity) {
    EXPECT_EQ(negotiate_image(""), ImageFormat::kPng);
    EXPECT_EQ(negotiate_image("*/*"), ImageFormat::kPng);
    EXPECT_EQ(negotiate_image("application/json"), ImageFormat::kJson);
    EXPECT_EQ(negotiate_image("image/*"), ImageFormat::kPng);
    EXPECT_EQ(negotiate_image("application/json, */*;q=0.1"), ImageFormat::kJson);
    EXPECT_EQ(negotiate_image("image/png;q=0, */*"), ImageFormat::kJson);
    EXPECT_EQ(negotiate_image("text/html"), ImageFormat::kNone);
    EXPECT_EQ(negotiate_image("image/png;q=0"), ImageFormat::kNone);
    EXPECT_EQ(negotiate_image("image/png;q=bogus, application/json"), ImageFormat::kJson);
}

TEST(ContentType, JsonWithParameters) {
    EXPECT_TRUE(is_json_content_type("application/json"));
    EXPECT_TRUE(is_json_content_type("application/json; charset=utf-8"));
    EXPECT_TRUE(is_json_content_type("APPLICATION/JSON;charset=\"UTF-8\""));
    EXPECT_FALSE(is_json_content_type("application/json; charset=iso-8859-1"));
    EXPECT_FALSE(is_json_content_type("application/jsonx"));
    EXPECT_FALSE(is_json_content_type("text/json"));
    EXPECT_FALSE(is_json_content_type(""));
}

TEST(IfNoneMatch, WeakComparisonOverLists) {
    EXPECT_TRUE(if_none_match("\"abc\"", "\"abc\""));
    EXPECT_TRUE(if_none_match("W/\"abc\"", "\"abc\""));
    EXPECT_TRUE(if_none_match("\"x\", \"abc\"", "\"abc\""));
    EXPECT_TRUE(if_none_match("*", "\"abc\""));
    EXPECT_FALSE(if_none_match("\"abcd\"", "\"abc\""));
    EXPECT_FALSE(if_none_match("abc", "\"abc\""));
}

}  // namespace
}  // namespace shadelab::server
