#include "api/json_reader.h"

#include <gtest/gtest.h>

namespace shadelab::api {
namespace {

TEST(ObjectReader, UnknownFieldIsNamed) {
    json j = {{"shading", "phong"}, {"shadng", "flat"}};
    Errors errors;
    ObjectReader r(j, "", errors);
    auto s = r.one_of("shading", {"flat", "gouraud", "phong"});
    r.finish();
    EXPECT_EQ(s, "phong");
    Problem p = errors.problem();
    EXPECT_EQ(p.status, 422);
    ASSERT_EQ(p.errors.size(), 1u);
    EXPECT_EQ(p.errors[0].pointer, "/shadng");
}

TEST(ObjectReader, NullReadsAsAbsent) {
    json j = {{"image", nullptr}};
    Errors errors;
    ObjectReader r(j, "", errors);
    EXPECT_EQ(r.find("image"), nullptr);
    EXPECT_EQ(r.number("k", 0, 10, 1.0), 1.0);
    r.finish();
    EXPECT_TRUE(errors.empty());
}

TEST(ObjectReader, TypedReadsReportPointers) {
    json j = json::parse(R"({"width": 0, "gamma": "x", "c": [1, 2], "n": 2.5, "b": 1,
                             "col": [0.5, 2, 0], "nested": {"x": true}})");
    Errors errors;
    ObjectReader r(j, "/req", errors);
    EXPECT_FALSE(r.integer("width", 1, 8192));
    EXPECT_FALSE(r.number("gamma", 0.1, 10));
    EXPECT_FALSE(r.vec3("c"));
    EXPECT_FALSE(r.integer("n", 0, 10));
    EXPECT_FALSE(r.boolean("b"));
    EXPECT_FALSE(r.color("col"));
    EXPECT_FALSE(r.number("missing", 0, 1));
    r.find("nested");
    r.finish();
    Problem p = errors.problem();
    std::vector<std::string> ptrs;
    for (auto& e : p.errors) ptrs.push_back(e.pointer);
    EXPECT_EQ(ptrs, (std::vector<std::string>{"/req/width", "/req/gamma", "/req/c", "/req/n",
                                              "/req/b", "/req/col/1", "/req/missing"}));
}

TEST(ObjectReader, PointerTokensAreEscaped) {
    json j = {{"a/b~c", 1}};
    Errors errors;
    ObjectReader r(j, "", errors);
    r.finish();
    ASSERT_EQ(errors.problem().errors.size(), 1u);
    EXPECT_EQ(errors.problem().errors[0].pointer, "/a~1b~0c");
}

TEST(ObjectReader, NotAnObjectIsReported) {
    json j = json::array();
    Errors errors;
    ObjectReader r(j, "/x", errors);
    EXPECT_FALSE(r.valid());
    EXPECT_EQ(errors.problem().errors.at(0).pointer, "/x");
}

TEST(ReadInteger, AcceptsIntegralDoublesOnly) {
    Errors errors;
    EXPECT_EQ(read_integer(json(4.0), "/a", errors, 0, 10), 4);
    EXPECT_FALSE(read_integer(json(4.5), "/a", errors, 0, 10));
    EXPECT_FALSE(read_integer(json(18446744073709551615ull), "/a", errors, 0, 10));
    EXPECT_FALSE(read_integer(json(-1), "/a", errors, 0, 10));
}

TEST(Errors, LimitFirstMeans413) {
    Errors errors;
    errors.add_limit("/width", "over the limit");
    errors.add("/x", "bad");
    EXPECT_EQ(errors.problem().status, 413);
}

}  // namespace
}  // namespace shadelab::api
