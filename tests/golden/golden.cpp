#include "tests/golden/golden.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <span>
#include <vector>

#include "api/json_parse.h"
#include "api/png_codec.h"

namespace shadelab::golden {

namespace fs = std::filesystem;

namespace {

bool updating() {
    const char* v = std::getenv("SHADELAB_UPDATE_GOLDENS");
    return v != nullptr && std::string(v) == "1";
}

std::string read_file(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
}

void write_png(const fs::path& path, const core::Image8& image) {
    fs::create_directories(path.parent_path());
    const auto bytes = api::encode_png(image);
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

fs::path examples_dir(const std::string& area) {
    return fs::path(SHADELAB_SOURCE_DIR) / "examples" / area;
}

core::Image8 run_example(api::Kind kind, const std::string& area, const std::string& name) {
    auto body = api::parse_json_strict(read_file(examples_dir(area) / (name + ".json")));
    EXPECT_TRUE(body.has_value()) << area << "/" << name << ".json";
    if (!body) return {};
    auto task = api::prepare(kind, *body, api::Limits{});
    EXPECT_TRUE(task.has_value()) << name << ": " << (task ? "" : task.error().to_json().dump());
    if (!task) return {};
    core::RunControl control;
    auto out = (*task)->run(control);
    EXPECT_TRUE(out.has_value()) << name;
    if (!out) return {};
    const auto* image = std::get_if<api::ImageOutput>(&*out);
    EXPECT_NE(image, nullptr) << name << " gave no image";
    return image != nullptr ? image->image : core::Image8{};
}

void expect_golden(const std::string& area, const std::string& name, const core::Image8& actual) {
    ASSERT_GT(actual.width, 0) << name;
    const fs::path golden = examples_dir(area) / (name + ".png");
    if (updating()) {
        write_png(golden, actual);
        GTEST_SKIP() << "updated " << golden;
    }
    const std::string bytes = read_file(golden);
    ASSERT_FALSE(bytes.empty()) << golden << " is missing (scripts/update-goldens.sh makes it)";
    auto expected = api::decode_png(
        std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), api::Limits{},
        "/golden");
    ASSERT_TRUE(expected.has_value()) << golden << ": " << expected.error().detail;
    ASSERT_EQ(expected->width, actual.width) << golden;
    ASSERT_EQ(expected->height, actual.height) << golden;

    // Every channel of every pixel; the difference image shows where (|actual - golden| x 32).
    std::size_t differing = 0;
    int max_error = 0, first_x = -1, first_y = -1;
    core::Image8 diff(actual.width, actual.height);
    for (int y = 0; y < actual.height; ++y)
        for (int x = 0; x < actual.width; ++x) {
            const core::Rgb8 a = actual.at(x, y), e = expected->at(x, y);
            core::Rgb8 d{};
            bool differs = false;
            for (int c = 0; c < 3; ++c) {
                const int err = std::abs(int(a[c]) - int(e[c]));
                max_error = std::max(max_error, err);
                d[c] = static_cast<std::uint8_t>(std::min(255, err * 32));
                differs = differs || err != 0;
            }
            diff.set(x, y, d);
            if (differs && differing++ == 0) {
                first_x = x;
                first_y = y;
            }
        }
    if (differing != 0) {
        const fs::path out = fs::path(SHADELAB_BINARY_DIR) / "golden" / area;
        write_png(out / (name + "_actual.png"), actual);
        write_png(out / (name + "_diff.png"), diff);
        ADD_FAILURE() << area << "/" << name << ": " << differing << " of "
                      << std::size_t(actual.width) * std::size_t(actual.height)
                      << " pixels differ from " << golden << " (first at (" << first_x << ", "
                      << first_y << "), largest channel difference " << max_error << "); actual and "
                      << "difference images in " << out;
    }
}

}  // namespace shadelab::golden
