// POST /v1/render bodies through api::prepare and Task::run, no sockets: defaults, every bad
// field named by its JSON pointer, limits (413) before tessellation, degenerate scenes.
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "api/json_parse.h"
#include "api/json_reader.h"
#include "api/operation.h"

namespace shadelab::api {
namespace {

json body(const std::string& text) {
    auto j = parse_json_strict(text);
    EXPECT_TRUE(j.has_value()) << text;
    return j ? *j : json();
}

/// A small valid scene; `extra` is spliced into the top-level object.
json scene(const std::string& objects, const std::string& extra = "") {
    const bool own_camera = extra.find("\"camera\"") != std::string::npos;
    return body(std::string(R"({"width": 32, "height": 24, )") +
                (own_camera ? "" : R"("camera": {"eye": [0, 0, 5]}, )") +
                R"("lights": [{"type": "point", "position": [3, 3, 5]}],
                    "objects": )" + objects + (extra.empty() ? "" : ", " + extra) + "}");
}

Problem expect_problem(const json& b, int status, const std::string& pointer,
                       const Limits& limits = {}) {
    auto p = prepare(Kind::kRender, b, limits);
    EXPECT_FALSE(p.has_value()) << b.dump();
    if (p) return {};
    EXPECT_EQ(p.error().status, status) << p.error().to_json().dump();
    bool found = false;
    for (const FieldError& e : p.error().errors) found = found || e.pointer == pointer;
    EXPECT_TRUE(found) << "no error at " << pointer << " in " << p.error().to_json().dump();
    return p.error();
}

ImageOutput run_ok(const json& b, const Limits& limits = {}) {
    auto p = prepare(Kind::kRender, b, limits);
    EXPECT_TRUE(p.has_value()) << (p ? "" : p.error().to_json().dump());
    if (!p) return {};
    core::RunControl control;
    auto out = (*p)->run(control);
    EXPECT_TRUE(out.has_value());
    if (!out) return {};
    return std::get<ImageOutput>(*out);
}

TEST(RenderRequest, TheExampleOfApiMdRenders) {
    const json b = body(R"({ "width": 64, "height": 64, "background": [0, 0, 0],
      "camera": { "projection": "perspective", "eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 45 },
      "ambient": [0.2, 0.2, 0.2],
      "lights": [ { "type": "point", "position": [5, 5, 5], "intensity": [1, 1, 1] },
                  { "type": "directional", "direction": [-1, -1, -1], "intensity": [0.5, 0.5, 0.5] } ],
      "attenuation": { "enabled": true, "k": 1.0 },
      "materials": { "matte": { "ka": [1, 1, 1], "kd": [0.8, 0.2, 0.2], "ks": 0.5, "shininess": 32 },
                     "curve": { "kd": [0.5, 0.5, 0.5], "w_curve": [[0, 0.1], [60, 0.3], [90, 1.0]], "shininess": 100 } },
      "objects": [ { "type": "sphere", "center": [0, 0, 0], "radius": 1, "segments": 32, "material": "matte" },
                   { "type": "mesh", "vertices": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]], "faces": [[0,1,2,3]],
                     "normals": null, "material": "matte",
                     "transform": [ { "rotate": { "axis": "x", "angle_deg": 60 } }, { "translate": [0, 0, -1] } ] },
                   { "type": "obj", "text": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "material": "curve" } ],
      "shading": "phong", "fill": "parity", "connectivity": 4, "cull_backfaces": true, "gamma": 1.0 })");
    const ImageOutput out = run_ok(b);
    EXPECT_EQ(out.image.width, 64);
    EXPECT_EQ(out.image.height, 64);
    EXPECT_EQ(out.stats["faces"], 32 * 16 + 1 + 1);
    EXPECT_GT(out.stats["pixels_shaded"].get<int>(), 500);
    EXPECT_TRUE(out.stats.contains("time_ms"));
}

TEST(RenderRequest, EveryPrimitiveWithDefaults) {
    for (const char* type : {"sphere", "box", "cylinder", "torus", "plane"}) {
        const ImageOutput out =
            run_ok(scene(std::string(R"([{"type": ")") + type + R"("}])",
                         R"("camera": {"eye": [2, 3, 4]})"));
        EXPECT_GT(out.stats["pixels_shaded"].get<int>(), 0) << type;
    }
}

TEST(RenderRequest, UnknownFieldsAreNamed) {
    expect_problem(scene("[]", R"("shadng": "flat")"), 422, "/shadng");
    expect_problem(body(R"({"width": 8, "height": 8, "camera": {"fovy": 30}})"), 422, "/camera/fovy");
    expect_problem(scene(R"([{"type": "sphere", "radus": 2}])"), 422, "/objects/0/radus");
    expect_problem(scene(R"([{"type": "mesh", "vertices": [], "faces": [], "center": [0,0,0]}])"), 422,
                   "/objects/0/center");
    expect_problem(scene("[]", R"("materials": {"m": {"kd": [1,1,1], "spec": 1}})"), 422,
                   "/materials/m/spec");
    expect_problem(scene("[]", R"("attenuation": {"on": true})"), 422, "/attenuation/on");
    expect_problem(body(R"({"width": 8, "height": 8, "lights": [{"type": "point", "position": [0,0,0], "colour": [1,1,1]}]})"),
                   422, "/lights/0/colour");
}

TEST(RenderRequest, BadScenesAre422WithPointers) {
    expect_problem(scene(R"([{"type": "mesh", "vertices": [[0,0,0],[1,0,0],[0,1,0]], "faces": [[0, 1, 7]]}])"),
                   422, "/objects/0/faces/0");
    expect_problem(scene(R"([{"type": "mesh", "vertices": [[0,0,0],[1,0,0],[0,1,0]], "faces": [[0, 1]]}])"),
                   422, "/objects/0/faces/0");
    expect_problem(scene(R"([{"type": "mesh", "vertices": [[0,0,0],[1,0,0],[0,1,0]], "faces": [[0, 1, -1]]}])"),
                   422, "/objects/0/faces/0");
    expect_problem(scene(R"([{"type": "mesh", "vertices": [[0,0,0],[1,0,0],[0,1,0]], "faces": [[0, 1, 2]],
                               "normals": [[0,0,1],[0,0,0],[0,0,1]]}])"),
                   422, "/objects/0/normals/1");
    expect_problem(scene(R"([{"type": "mesh", "vertices": [[0,0,0],[1,0,0],[0,1,0]], "faces": [[0, 1, 2]],
                               "normals": [[0,0,1]]}])"),
                   422, "/objects/0/normals");
    expect_problem(scene(R"([{"type": "sphere", "radius": 0}])"), 422, "/objects/0/radius");
    expect_problem(scene(R"([{"type": "sphere", "segments": 2}])"), 422, "/objects/0/segments");
    expect_problem(scene(R"([{"type": "box", "size": [1, 0, 1]}])"), 422, "/objects/0/size/1");
    expect_problem(scene(R"([{"type": "teapot"}])"), 422, "/objects/0/type");
    expect_problem(scene(R"([{"type": "sphere", "transform": [{"rotate": {"axis": [0,0,0], "angle_deg": 5}}]}])"),
                   422, "/objects/0/transform/0/rotate/axis");
    expect_problem(body(R"({"width": 8, "height": 8, "camera": {"eye": [1, 2, 3], "target": [1, 2, 3]}})"), 422,
                   "/camera/target");
    expect_problem(body(R"({"width": 8, "height": 8, "camera": {"eye": [0, 5, 0], "target": [0, 0, 0]}})"), 422,
                   "/camera/up");
    expect_problem(body(R"({"width": 8, "height": 8, "camera": {"up": [0, 0, 0]}})"), 422, "/camera/up");
    expect_problem(body(R"({"width": 8, "height": 8, "camera": {"near": 5, "far": 2}})"), 422, "/camera/far");
    expect_problem(body(R"({"width": 8, "height": 8, "camera": {"near": 0}})"), 422, "/camera/near");
    expect_problem(body(R"({"width": 8, "height": 8, "camera": {"fov_y_deg": 180}})"), 422, "/camera/fov_y_deg");
    expect_problem(body(R"({"width": 8, "height": 8, "lights": [{"type": "directional", "direction": [0, 0, 0]}]})"),
                   422, "/lights/0/direction");
    expect_problem(body(R"({"width": 8, "height": 8, "lights": [{"type": "point"}]})"), 422, "/lights/0/position");
    expect_problem(body(R"({"width": 8, "height": 8, "attenuation": {"enabled": true, "k": 0}})"), 422,
                   "/attenuation/k");
    expect_problem(body(R"({"width": 8, "height": 8, "gamma": 0})"), 422, "/gamma");
    expect_problem(body(R"({"width": 8, "height": 8, "connectivity": 6})"), 422, "/connectivity");
    expect_problem(body(R"({"width": 8, "height": 8, "shading": "smooth"})"), 422, "/shading");
    expect_problem(body(R"({"width": 0, "height": 8})"), 422, "/width");
    expect_problem(body(R"({"height": 8})"), 422, "/width");
    expect_problem(body(R"({"width": 8, "height": 8, "background": [2, 0, 0]})"), 422, "/background/0");
}

TEST(RenderRequest, ObjTextIsParsedByTheTaskAndItsErrorsAre422sOfTheRun) {
    // Preparing (on an I/O thread) only counts the OBJ's v and f lines; the worker parses it.
    auto p = prepare(Kind::kRender, scene(R"([{"type": "obj", "text": "v 0 0 0\nv 1 0 0\nf 1 2 3\n"}])"), {});
    ASSERT_TRUE(p.has_value()) << p.error().to_json().dump();
    core::RunControl control;
    auto out = (*p)->run(control);
    ASSERT_FALSE(out.has_value());
    EXPECT_EQ(out.error().status, 422);
    ASSERT_EQ(out.error().errors.size(), 1u);
    EXPECT_EQ(out.error().errors[0].pointer, "/objects/0/text");
    EXPECT_NE(out.error().errors[0].message.find("line 3"), std::string::npos)
        << out.error().errors[0].message;
}

TEST(RenderRequest, MemoryEstimateCountsPixelsAndWhatPrimitivesWouldMake) {
    // The estimate follows the counts of core's *_counts, computed without tessellating:
    // a sphere of n segments has n * (n / 2) faces (the v1 API).
    auto small = prepare(Kind::kRender, scene(R"([{"type": "sphere", "segments": 8}])"), {});
    auto big = prepare(Kind::kRender, scene(R"([{"type": "sphere", "segments": 1400}])"), {});
    ASSERT_TRUE(small && big);
    // At least a position and a normal (two dvec3, 48 bytes) per vertex, about one per face.
    const std::uint64_t faces_big = 1400ull * 700ull;
    EXPECT_GE((*big)->memory_bytes() - (*small)->memory_bytes(), faces_big * 48);
    auto canvas = prepare(Kind::kRender, body(R"({"width": 4096, "height": 4096})"), {});
    ASSERT_TRUE(canvas);
    // At least an RGBA8 image, a float depth buffer and the PNG's raw rows per pixel.
    EXPECT_GE((*canvas)->memory_bytes(), 4096ull * 4096ull * (4 + 4 + 4));
}

TEST(RenderRequest, MaterialsAreCheckedByName) {
    const std::string mats = R"("materials": {"a": {"kd": [1, 0, 0]}})";
    expect_problem(scene(R"([{"type": "sphere"}])", mats), 422, "/objects/0/material");
    expect_problem(scene(R"([{"type": "sphere", "material": "b"}])", mats), 422, "/objects/0/material");
    expect_problem(scene(R"([{"type": "sphere", "material": "a"}])"), 422, "/objects/0/material");
    expect_problem(scene("[]", R"("materials": {"a": {"ks": 0.5, "w_curve": [[0, 1]]}})"), 422,
                   "/materials/a/w_curve");
    expect_problem(scene("[]", R"("materials": {"a": {"w_curve": [[0, 1], [40, 0.5], [40, 1]]}})"), 422,
                   "/materials/a/w_curve/2/0");
    expect_problem(scene("[]", R"("materials": {"a": {"w_curve": []}})"), 422, "/materials/a/w_curve");
    expect_problem(scene("[]", R"("materials": {"a": {"kd": [1, 0]}})"), 422, "/materials/a/kd");
    EXPECT_GT(run_ok(scene(R"([{"type": "sphere", "material": "a"}])", mats)).stats["pixels_shaded"].get<int>(), 0);
}

TEST(RenderRequest, LimitsAre413BeforeTessellating) {
    // 2000 segments: 2000 x 1000 faces, over the default 2,000,000? 2,000,000 is the limit:
    // 2001 segments gives 2001 * 1000 faces.
    expect_problem(scene(R"([{"type": "sphere", "segments": 2001}])"), 413, "/objects/0/segments");
    expect_problem(scene(R"([{"type": "torus", "segments": 1000000, "rings": 1000000}])"), 413,
                   "/objects/0/segments");
    Limits small;
    small.max_faces = 10;
    expect_problem(scene(R"([{"type": "box"}, {"type": "box"}])"), 413, "/objects/1", small);
    small = Limits{};
    small.max_vertices = 5;
    expect_problem(scene(R"([{"type": "obj", "text": "v 0 0 0\nv 0 0 0\nv 0 0 0\nv 0 0 0\nv 0 0 0\nv 0 0 0\n"}])"),
                   413, "/objects/0/text", small);
    expect_problem(body(R"({"width": 9000, "height": 8})"), 413, "/width");
    expect_problem(body(R"({"width": 8192, "height": 8192})"), 413, "/width");
    EXPECT_TRUE(prepare(Kind::kRender, scene(R"([{"type": "box"}])"), small).has_value() == false);
}

TEST(RenderRequest, DegenerateScenesRenderByTheRules) {
    // Repeated and collinear vertices: skipped; an empty mesh: nothing; an eye inside the scene.
    const ImageOutput out = run_ok(scene(R"([
        {"type": "mesh", "vertices": [[0,0,0],[1,0,0],[2,0,0],[0,1,0]], "faces": [[0,1,2],[0,0,3],[0,1,3]]},
        {"type": "mesh", "vertices": [], "faces": []},
        {"type": "box", "transform": [{"scale": [1, 0, 1]}]},
        {"type": "sphere", "radius": 10}])", R"("cull_backfaces": false)"));
    EXPECT_EQ(out.stats["faces_degenerate"], 2 + 4);
    EXPECT_GT(out.stats["faces_clipped"].get<int>(), 0);  // the big sphere around the eye
}

TEST(RenderRequest, SeedFillAndAllShadingsRun) {
    for (const char* shading : {"flat", "gouraud", "phong"})
        for (const char* fill : {R"("fill": "parity")", R"("fill": "seed", "connectivity": 8)",
                                 R"("fill": "seed", "connectivity": 4)"}) {
            const ImageOutput out = run_ok(scene(R"([{"type": "sphere", "segments": 12}])",
                                                 std::string(R"("shading": ")") + shading + "\", " + fill));
            EXPECT_GT(out.stats["pixels_shaded"].get<int>(), 50) << shading << fill;
        }
}

TEST(RenderRequest, CanceledRunIs409) {
    auto p = prepare(Kind::kRender, scene(R"([{"type": "sphere"}])"), {});
    ASSERT_TRUE(p.has_value());
    core::RunControl control;
    control.request_cancel();
    auto out = (*p)->run(control);
    ASSERT_FALSE(out.has_value());
    EXPECT_EQ(out.error().status, 409);
}

TEST(RenderRequest, ParallelCameraDefaultsToThePerspectiveFraming) {
    // A sphere of radius 1 at distance 5 with fov 45: view_height = 2·5·tan(22.5°) ≈ 4.14, so
    // the disc spans about 2 / 4.14 of the image height in both projections.
    const ImageOutput persp = run_ok(scene(R"([{"type": "sphere"}])"));
    const ImageOutput par =
        run_ok(scene(R"([{"type": "sphere"}])", R"("camera": {"eye": [0, 0, 5], "projection": "parallel"})"));
    const double a = persp.stats["pixels_shaded"].get<double>(), b = par.stats["pixels_shaded"].get<double>();
    EXPECT_NEAR(a / b, 1.0, 0.15);
}

}  // namespace
}  // namespace shadelab::api

namespace shadelab::api {
namespace {

/// Every number of a small scene replaced, one at a time, by hostile values: each request is a
/// 413/422 or renders; none crashes or hangs (run under the asan-ubsan preset too).
TEST(RenderRequest, HostileNumbersNeverCrash) {
    const json base = body(R"({"width": 24, "height": 16,
      "camera": {"projection": "perspective", "eye": [0, 1, 4], "target": [0, 0, 0], "up": [0, 1, 0],
                 "fov_y_deg": 45, "near": 0.1, "far": 100},
      "ambient": [0.2, 0.2, 0.2],
      "lights": [{"type": "point", "position": [3, 3, 3], "intensity": [1, 1, 1]},
                 {"type": "directional", "direction": [-1, -1, -1]}],
      "attenuation": {"enabled": true, "k": 1},
      "materials": {"m": {"ka": [1, 1, 1], "kd": [0.5, 0.5, 0.5], "w_curve": [[0, 0.1], [90, 1]], "shininess": 8}},
      "objects": [{"type": "sphere", "radius": 1, "segments": 8, "material": "m",
                   "transform": [{"scale": [1, 2, 1]}, {"rotate": {"axis": [1, 1, 0], "angle_deg": 30}}]},
                  {"type": "torus", "major_radius": 1, "minor_radius": 0.2, "segments": 6, "rings": 4, "material": "m"},
                  {"type": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "faces": [[0, 1, 2]], "material": "m"}],
      "gamma": 2.2})");
    std::vector<json::json_pointer> numbers;
    std::function<void(const json&, const json::json_pointer&)> collect = [&](const json& j,
                                                                            const json::json_pointer& p) {
        if (j.is_number()) numbers.push_back(p);
        if (j.is_array())
            for (std::size_t i = 0; i < j.size(); ++i) collect(j[i], p / i);
        if (j.is_object())
            for (auto it = j.begin(); it != j.end(); ++it) collect(it.value(), p / it.key());
    };
    collect(base, json::json_pointer());
    ASSERT_GT(numbers.size(), 40u);
    int rendered = 0, rejected = 0;
    for (const auto& p : numbers)
        for (double v : {0.0, -1.0, 1e9, -1e9, 1e-300, 1e300, 0.5, 3.0}) {
            json b = base;
            b[p] = v;
            auto task = prepare(Kind::kRender, b, Limits{});
            if (!task) {
                EXPECT_TRUE(task.error().status == 413 || task.error().status == 422)
                    << p.to_string() << " = " << v << ": " << task.error().status;
                EXPECT_FALSE(task.error().errors.empty());
                ++rejected;
                continue;
            }
            core::RunControl control;
            auto out = (*task)->run(control);
            EXPECT_TRUE(out.has_value()) << p.to_string() << " = " << v;
            ++rendered;
        }
    EXPECT_GT(rendered, 0);
    EXPECT_GT(rejected, 0);
}

}  // namespace
}  // namespace shadelab::api
