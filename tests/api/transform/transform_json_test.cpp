#include "api/transform/transform_json.h"

#include <gtest/gtest.h>

#include <numbers>

namespace shadelab::api {
namespace {

/// The pointers of all errors `text` gives when read as a transform list at "/t".
std::vector<std::string> list_errors(const std::string& text) {
    Errors errors;
    auto steps = read_transform_list(json::parse(text), "/t", errors);
    std::vector<std::string> out;
    for (const auto& e : errors.problem().errors) out.push_back(e.pointer);
    EXPECT_EQ(steps.has_value(), out.empty()) << text;
    return out;
}

TEST(TransformJson, ReadsAllStepKinds) {
    Errors errors;
    auto steps = read_transform_list(json::parse(R"([
        {"translate": [1, 2, 3]},
        {"rotate": {"axis": "x", "angle_deg": 90}},
        {"rotate": {"axis": [0, 3, 4], "angle_deg": -30, "through": [5, 5, 5]}},
        {"scale": 2}, {"scale": [1, 2, 3]}])"),
                                     "/transform", errors);
    ASSERT_TRUE(steps) << errors.problem().detail;
    ASSERT_EQ(steps->size(), 5u);
    EXPECT_EQ(std::get<core::Translate>((*steps)[0]).offset, glm::dvec3(1, 2, 3));
    const auto& rx = std::get<core::Rotate>((*steps)[1]);
    EXPECT_EQ(rx.axis, core::AxisKind::kX);
    EXPECT_DOUBLE_EQ(rx.angle_rad, std::numbers::pi / 2);
    EXPECT_FALSE(rx.through);
    const auto& ru = std::get<core::Rotate>((*steps)[2]);
    EXPECT_EQ(ru.axis, core::AxisKind::kArbitrary);
    EXPECT_EQ(ru.direction, glm::dvec3(0, 3, 4));
    EXPECT_DOUBLE_EQ(ru.angle_rad, -std::numbers::pi / 6);
    EXPECT_EQ(*ru.through, glm::dvec3(5, 5, 5));
    EXPECT_EQ(std::get<core::Scale>((*steps)[3]).factors, glm::dvec3(2, 2, 2));
    EXPECT_EQ(std::get<core::Scale>((*steps)[4]).factors, glm::dvec3(1, 2, 3));
}

TEST(TransformJson, BadFieldsNameTheirPointers) {
    using V = std::vector<std::string>;
    EXPECT_EQ(list_errors(R"([{"rotate": {"axis": [0, 0, 0], "angle_deg": 10}}])"),
              V{"/t/0/rotate/axis"});
    EXPECT_EQ(list_errors(R"([{"rotate": {"axis": "w", "angle_deg": 10}}])"),
              V{"/t/0/rotate/axis"});
    EXPECT_EQ(list_errors(R"([{"rotate": {"axis": 3, "angle_deg": 10}}])"), V{"/t/0/rotate/axis"});
    EXPECT_EQ(list_errors(R"([{"rotate": {"axis": "x", "angle_deg": "60"}}])"),
              V{"/t/0/rotate/angle_deg"});
    EXPECT_EQ(list_errors(R"([{"rotate": {"axis": "x"}}])"), V{"/t/0/rotate/angle_deg"});
    EXPECT_EQ(list_errors(R"([{"rotate": {"angle_deg": 5}}])"), V{"/t/0/rotate/axis"});
    EXPECT_EQ(list_errors(R"([{"rotate": {"axis": "x", "angle_deg": 5, "angle": 3}}])"),
              V{"/t/0/rotate/angle"});
    EXPECT_EQ(list_errors(R"([{"rotate": {"axis": [1, "a", 0], "angle_deg": 5}}])"),
              V{"/t/0/rotate/axis/1"});
    EXPECT_EQ(list_errors(R"([{"rotate": {"axis": "x", "angle_deg": 5, "through": [1, 2]}}])"),
              V{"/t/0/rotate/through"});
    EXPECT_EQ(list_errors(R"([{"translate": [1, 2, 3]}, {"translate": [1, null, 3]}])"),
              V{"/t/1/translate/1"});
    EXPECT_EQ(list_errors(R"([{"scale": "big"}])"), V{"/t/0/scale"});
    EXPECT_EQ(list_errors(R"([{"shear": [1, 2, 3]}])"), V{"/t/0/shear"});
    EXPECT_EQ(list_errors(R"([{"translate": [1, 2, 3], "scale": 2}])"), V{"/t/0"});
    EXPECT_EQ(list_errors(R"([{}])"), V{"/t/0"});
    EXPECT_EQ(list_errors(R"([7])"), V{"/t/0"});
    EXPECT_EQ(list_errors(R"({"translate": [1, 2, 3]})"), V{"/t"});
    EXPECT_EQ(list_errors(R"([{"scale": 1e300}])"), V{"/t/0/scale"});
    EXPECT_EQ(list_errors(R"([{"rotate": {"axis": "x", "angle_deg": 1e300}}])"),
              V{"/t/0/rotate/angle_deg"});
    // Errors in several elements are all reported.
    EXPECT_EQ(list_errors(R"([{"scale": "a"}, {"translate": 1}])"),
              (V{"/t/0/scale", "/t/1/translate"}));
}

TEST(TransformJson, TooManyStepsIs413) {
    json list = json::array();
    for (std::size_t i = 0; i <= kMaxTransformSteps; ++i) list.push_back({{"scale", 1}});
    Errors errors;
    EXPECT_FALSE(read_transform_list(list, "/t", errors));
    EXPECT_EQ(errors.problem().status, 413);
}

}  // namespace
}  // namespace shadelab::api
