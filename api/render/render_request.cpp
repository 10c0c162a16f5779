/// \file
/// POST /v1/render: the request body of the v1 API read into a core::Scene (every field, defaults,
/// unknown fields rejected, each bad field named by its JSON pointer), the vertex and face counts
/// checked against the limits before anything is tessellated, and a Task that renders it.
/// Preparing only reads and validates (it runs on an I/O thread): primitives are tessellated and
/// OBJ text is parsed by the task, on a worker; their counts are computed without producing them.
/// An OBJ text that does not parse is therefore a 422 of the run (a failed job), not of prepare.
///
/// Choices where the v1 API is silent (also in the OpenAPI document):
/// - `width`, `height` are required; `camera` may be omitted (eye [0, 0, 5], target [0, 0, 0],
///   up [0, 1, 0]); a parallel camera without `view_height` frames what the perspective one
///   would at the target: view_height = 2·|eye − target|·tan(fov_y / 2).
/// - `ambient` defaults to [0.2, 0.2, 0.2], `lights` to none, `shading` to "phong", `background`
///   to black; `background` is written as given (gamma applies to lit surfaces only).
/// - Light intensities and the ambient light are >= 0 and may exceed 1 (attenuation divides
///   them); `ks` and `w_curve` are mutually exclusive; a material's missing fields take the
///   default white material's values (ka 1, kd 0.8, ks 0.2, shininess 16).
/// - Primitive defaults fit the unit sphere: radius 1, box and plane size 2, cylinder height 2,
///   torus major 1 and minor 0.25 radius, segments 32, torus rings 16.
/// - Degenerate faces (repeated or collinear vertices, zero area) are skipped and counted as
///   `faces_degenerate`; a face of fewer than 3 vertices, an index out of range and a zero-length
///   normal are 422s; an empty mesh draws nothing.

#include <chrono>
#include <functional>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <thread>

#include "api/prepare_by_kind.h"
#include "api/json_reader.h"
#include "api/transform/transform_json.h"
#include "core/common/executor.h"
#include "core/geometry/obj.h"
#include "core/geometry/primitives.h"
#include "core/render/renderer.h"
#include "core/transform/transform_step.h"

namespace shadelab::api {

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;
constexpr double kMaxIntensity = 1e6;
constexpr double kMaxShininess = 1e4;
constexpr long long kMaxSegments = 1'000'000;
constexpr std::size_t kMaxMaterialName = 256;
constexpr std::size_t kMaxObjText = 64u << 20;

/// The default white material of the v1 API.
core::Material default_material() { return core::Material{}; }

/// Makes an object's mesh on the worker: tessellates a primitive, parses OBJ text, or copies a
/// mesh read from the request. Errors are the request's (422 at the object's pointer).
using MeshSource = std::function<std::expected<core::Mesh, Problem>()>;

/// An object whose mesh the task makes when it runs.
struct PendingObject {
    MeshSource make;
    glm::dmat4 world_from_model{1.0};
    std::uint32_t material = 0;
};

/// Bytes a render holds, estimated from what it will make. Peak RSS of `shadelab render`
/// (/usr/bin/time): a box on 4096 x 4096, 179 MB (10.7 B per pixel); a sphere of 1400 segments
/// (980,000 faces, 980,002 vertices) on 64 x 64, 352 MB (359 B per face and vertex); both, 411 MB.
/// Per pixel: framebuffer, depth, PNG rows and output; per vertex: positions, normals and their
/// transformed copies; per face: face records and band bins; with margin.
constexpr std::uint64_t kRenderBytesFixed = 64u << 10;
constexpr std::uint64_t kRenderBytesPerPixel = 12;
constexpr std::uint64_t kRenderBytesPerVertex = 120;
constexpr std::uint64_t kRenderBytesPerFace = 240;

class RenderTask final : public Task {
public:
    RenderTask(core::Scene scene, std::vector<PendingObject> objects, core::RenderOptions options,
               std::int64_t vertices, std::int64_t faces)
        : scene_(std::move(scene)), objects_(std::move(objects)), options_(options),
          vertices_(vertices), faces_(faces) {}

    [[nodiscard]] std::expected<Output, Problem> run(core::RunControl& control) const override {
        const auto start = std::chrono::steady_clock::now();
        // ---- Make the meshes (tessellate, parse OBJ): the costs that grow with the request --
        core::Scene scene = scene_;
        scene.objects.reserve(objects_.size());
        for (const PendingObject& o : objects_) {
            if (control.canceled()) return std::unexpected(canceled_problem());
            auto mesh = o.make();
            if (!mesh) return std::unexpected(std::move(mesh.error()));
            scene.objects.push_back({std::move(*mesh), o.world_from_model, o.material});
        }
        core::RenderOptions options = options_;
        // The runner's pool and choice of loops (the server's); else a pool of the cores.
        options.executor = control.executor();
        options.simd = control.simd();
        options.threads = options.executor != nullptr
                              ? static_cast<int>(options.executor->workers())
                              : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
        auto result = core::render(scene, options, control);
        if (!result) {
            if (result.error().code == core::ErrorCode::kCanceled) return std::unexpected(canceled_problem());
            return std::unexpected(invalid_field("", result.error().message));
        }
        const double ms = std::chrono::duration<double, std::milli>(
                              std::chrono::steady_clock::now() - start)
                              .count();
        const core::RenderStats& s = result->stats;
        ImageOutput out;
        out.image = std::move(result->image);
        out.stats = {{"vertices", s.vertices},
                     {"faces", s.faces},
                     {"faces_drawn", s.faces_drawn},
                     {"faces_culled", s.faces_culled},
                     {"faces_clipped", s.faces_clipped},
                     {"faces_outside", s.faces_outside},
                     {"faces_degenerate", s.faces_degenerate},
                     {"pixels_filled", s.pixels_filled},
                     {"pixels_shaded", s.pixels_shaded},
                     {"bands", s.bands},
                     {"threads", options.threads},
                     {"time_ms", std::round(ms * 1000.0) / 1000.0}};
        return Output{std::move(out)};
    }

    [[nodiscard]] std::int64_t pixels() const override {
        return static_cast<std::int64_t>(scene_.width) * scene_.height;
    }

    [[nodiscard]] std::uint64_t memory_bytes() const override {
        return kRenderBytesFixed + static_cast<std::uint64_t>(pixels()) * kRenderBytesPerPixel +
               static_cast<std::uint64_t>(vertices_) * kRenderBytesPerVertex +
               static_cast<std::uint64_t>(faces_) * kRenderBytesPerFace;
    }

private:
    core::Scene scene_;  ///< without objects: the task makes them
    std::vector<PendingObject> objects_;
    core::RenderOptions options_;
    std::int64_t vertices_ = 0;
    std::int64_t faces_ = 0;
};

/// A number > 0 (and <= hi).
std::optional<double> positive(ObjectReader& r, std::string_view key, double hi,
                               std::optional<double> def) {
    auto v = r.number(key, 0.0, hi, def);
    if (v && !(*v > 0.0)) {
        r.errors().add(r.ptr(key), "must be greater than 0");
        return std::nullopt;
    }
    return v;
}

/// A size: a positive number (all components) or [sx, sy, sz] (`components` 3) / [sx, sz] (2).
std::optional<glm::dvec3> read_size(ObjectReader& r, std::string_view key, int components,
                                    double def) {
    const json* v = r.find(key);
    if (!v) return glm::dvec3(def);
    const std::string p = r.ptr(key);
    if (v->is_number()) {
        auto s = read_number(*v, p, r.errors(), 0.0, kMaxCoordinate);
        if (!s) return std::nullopt;
        if (!(*s > 0.0)) {
            r.errors().add(p, "must be greater than 0");
            return std::nullopt;
        }
        return glm::dvec3(*s);
    }
    const std::string shape = components == 3 ? "[sx, sy, sz]" : "[sx, sz]";
    if (!v->is_array() || v->size() != static_cast<std::size_t>(components)) {
        r.errors().add(p, "must be a number or " + shape);
        return std::nullopt;
    }
    glm::dvec3 out(1.0);
    bool ok = true;
    for (int i = 0; i < components; ++i) {
        const std::string pi = pointer_join(p, static_cast<std::size_t>(i));
        auto c = read_number((*v)[static_cast<std::size_t>(i)], pi, r.errors(), 0.0, kMaxCoordinate);
        if (!c) {
            ok = false;
        } else if (!(*c > 0.0)) {
            r.errors().add(pi, "must be greater than 0");
            ok = false;
        } else {
            out[components == 3 ? i : (i == 0 ? 0 : 2)] = *c;
        }
    }
    if (!ok) return std::nullopt;
    return out;
}

std::optional<core::Material> read_material(const json& value, const std::string& pointer,
                                            Errors& errors) {
    ObjectReader r(value, pointer, errors);
    if (!r.valid()) return std::nullopt;
    core::Material m = default_material();
    bool ok = true;
    if (auto v = r.color("ka", m.ka)) m.ka = *v; else ok = false;
    if (auto v = r.color("kd", m.kd)) m.kd = *v; else ok = false;
    if (auto v = r.number("shininess", 0.0, kMaxShininess, m.shininess)) m.shininess = *v; else ok = false;
    const bool has_ks = r.has("ks");
    if (auto v = r.number("ks", 0.0, kMaxIntensity, m.ks)) m.ks = *v; else ok = false;
    if (const json* curve = r.find("w_curve")) {
        const std::string cp = r.ptr("w_curve");
        if (has_ks) {
            errors.add(cp, "give either ks or w_curve, not both");
            ok = false;
        }
        if (const json* arr = read_array(*curve, cp, errors, 1)) {
            for (std::size_t i = 0; i < arr->size(); ++i) {
                const std::string ip = pointer_join(cp, i);
                const json& point = (*arr)[i];
                if (!point.is_array() || point.size() != 2) {
                    errors.add(ip, "must be [theta_deg, w]");
                    ok = false;
                    continue;
                }
                auto theta = read_number(point[0], pointer_join(ip, 0), errors, 0.0, 180.0);
                auto w = read_number(point[1], pointer_join(ip, 1), errors, 0.0, kMaxIntensity);
                if (!theta || !w) {
                    ok = false;
                    continue;
                }
                if (!m.w_curve.empty() && !(*theta > m.w_curve.back().x)) {
                    errors.add(pointer_join(ip, 0), "theta must be strictly increasing");
                    ok = false;
                    continue;
                }
                m.w_curve.push_back({*theta, *w});
            }
        } else {
            ok = false;
        }
    }
    r.finish();
    if (!ok) return std::nullopt;
    return m;
}

std::optional<core::Light> read_light(const json& value, const std::string& pointer,
                                      Errors& errors) {
    ObjectReader r(value, pointer, errors);
    if (!r.valid()) return std::nullopt;
    core::Light light;
    bool ok = true;
    const auto type = r.one_of("type", {"point", "directional"});
    if (auto v = r.find("intensity")) {
        if (auto c = read_vec3(*v, r.ptr("intensity"), errors, 0.0, kMaxIntensity))
            light.intensity = *c;
        else
            ok = false;
    }
    if (!type) {
        ok = false;
    } else if (*type == "point") {
        light.type = core::LightType::kPoint;
        if (auto p = r.vec3("position")) light.position = *p; else ok = false;
    } else {
        light.type = core::LightType::kDirectional;
        if (auto d = r.vec3("direction")) {
            if (*d == glm::dvec3(0.0)) {
                errors.add(r.ptr("direction"), "must not be the zero vector");
                ok = false;
            }
            light.direction = *d;
        } else {
            ok = false;
        }
    }
    r.finish();
    if (!ok) return std::nullopt;
    return light;
}

std::optional<core::Camera> read_camera(const json* value, const std::string& pointer,
                                        Errors& errors) {
    core::Camera cam;
    if (!value) return cam;
    ObjectReader r(*value, pointer, errors);
    if (!r.valid()) return std::nullopt;
    bool ok = true;
    const auto projection = r.one_of("projection", {"perspective", "parallel"}, "perspective");
    if (!projection) ok = false;
    else cam.projection = *projection == "parallel" ? core::Projection::kParallel : core::Projection::kPerspective;
    if (auto v = r.vec3("eye", cam.eye)) cam.eye = *v; else ok = false;
    if (auto v = r.vec3("target", cam.target)) cam.target = *v; else ok = false;
    if (auto v = r.vec3("up", cam.up)) cam.up = *v; else ok = false;
    double fov_deg = 45.0;
    if (auto v = r.number("fov_y_deg", 0.0, 180.0, 45.0)) fov_deg = *v; else ok = false;
    cam.fov_y_rad = fov_deg * kRadPerDeg;
    const bool has_view_height = r.has("view_height");
    if (auto v = r.number("view_height", 0.0, kMaxCoordinate, 1.0)) cam.view_height = *v; else ok = false;
    if (auto v = r.number("near", -kMaxCoordinate, kMaxCoordinate, 0.1)) cam.near = *v; else ok = false;
    if (auto v = r.number("far", -kMaxCoordinate, kMaxCoordinate, 1000.0)) cam.far = *v; else ok = false;
    r.finish();
    if (!ok) return std::nullopt;
    if (!has_view_height) {
        // Frame at the target what the perspective view would (see the file comment).
        const double dist = glm::length(cam.target - cam.eye);
        const double h = 2.0 * dist * std::tan(0.5 * cam.fov_y_rad);
        cam.view_height = h > 0.0 && std::isfinite(h) ? h : 2.0;
    }
    if (auto problem = core::validate(cam)) {
        using F = core::CameraProblem::Field;
        const char* key = "target";
        switch (problem->field) {
            case F::kTarget: key = "target"; break;
            case F::kUp: key = "up"; break;
            case F::kNear: key = "near"; break;
            case F::kFar: key = "far"; break;
            case F::kFov: key = "fov_y_deg"; break;
            case F::kViewHeight: key = "view_height"; break;
        }
        errors.add(pointer_join(pointer, key), problem->message);
        return std::nullopt;
    }
    return cam;
}

/// Running totals of what the objects tessellate to, against the limits.
struct Budget {
    const Limits& limits;
    std::int64_t vertices = 0;
    std::int64_t faces = 0;
    bool exceeded = false;
    /// Adds `counts`; false (and a 413 error at `pointer`) when the request goes over a limit.
    bool take(core::MeshCounts counts, const std::string& pointer, Errors& errors) {
        if (exceeded) return false;
        vertices += counts.vertices;
        faces += counts.faces;
        if (vertices > limits.max_vertices) {
            errors.add_limit(pointer, "the scene would have " + std::to_string(vertices) +
                                          " vertices, over the limit of " +
                                          std::to_string(limits.max_vertices));
            exceeded = true;
        } else if (faces > limits.max_faces) {
            errors.add_limit(pointer, "the scene would have " + std::to_string(faces) +
                                          " faces, over the limit of " +
                                          std::to_string(limits.max_faces));
            exceeded = true;
        }
        return !exceeded;
    }
};

std::optional<core::Mesh> read_mesh_object(ObjectReader& r, Budget& budget) {
    Errors& errors = r.errors();
    const json* vertices = r.require("vertices");
    const json* faces = r.require("faces");
    const json* normals = r.find("normals");
    if (!vertices || !faces) return std::nullopt;
    const json* varr = read_array(*vertices, r.ptr("vertices"), errors);
    const json* farr = read_array(*faces, r.ptr("faces"), errors);
    if (!varr || !farr) return std::nullopt;
    if (!budget.take({static_cast<std::int64_t>(varr->size()), static_cast<std::int64_t>(farr->size())},
                     r.pointer(), errors))
        return std::nullopt;
    core::Mesh mesh;
    bool ok = true;
    mesh.positions.reserve(varr->size());
    for (std::size_t i = 0; i < varr->size(); ++i) {
        auto p = read_vec3((*varr)[i], pointer_join(r.ptr("vertices"), i), errors, -kMaxCoordinate,
                           kMaxCoordinate);
        if (p) mesh.positions.push_back(*p); else { ok = false; mesh.positions.emplace_back(0.0); }
    }
    if (normals) {
        const std::string np = r.ptr("normals");
        if (const json* narr = read_array(*normals, np, errors)) {
            if (narr->size() != varr->size()) {
                errors.add(np, "must have one normal per vertex (" + std::to_string(varr->size()) +
                                   "), got " + std::to_string(narr->size()));
                ok = false;
            } else {
                for (std::size_t i = 0; i < narr->size(); ++i) {
                    const std::string ip = pointer_join(np, i);
                    auto n = read_vec3((*narr)[i], ip, errors, -kMaxCoordinate, kMaxCoordinate);
                    if (!n) {
                        ok = false;
                    } else if (*n == glm::dvec3(0.0)) {
                        errors.add(ip, "a normal must not be the zero vector");
                        ok = false;
                    } else {
                        mesh.normals.push_back(*n);
                    }
                }
            }
        } else {
            ok = false;
        }
    }
    const std::string fp = r.ptr("faces");
    std::vector<std::uint32_t> face;
    for (std::size_t f = 0; f < farr->size(); ++f) {
        const std::string ip = pointer_join(fp, f);
        const json& jf = (*farr)[f];
        if (!jf.is_array()) {
            errors.add(ip, "must be an array of vertex indices, got " + type_phrase(jf));
            ok = false;
            continue;
        }
        if (jf.size() < 3) {
            errors.add(ip, "a face needs at least 3 vertices, got " + std::to_string(jf.size()));
            ok = false;
            continue;
        }
        face.clear();
        for (std::size_t k = 0; k < jf.size(); ++k) {
            const std::string kp = pointer_join(ip, k);
            const json& ji = jf[k];
            if (!ji.is_number_integer() && !(ji.is_number_float() && std::floor(ji.get<double>()) == ji.get<double>())) {
                errors.add(kp, "must be a vertex index (an integer), got " + type_phrase(ji));
                ok = false;
                continue;
            }
            const double idx = ji.get<double>();
            if (idx < 0 || idx >= static_cast<double>(varr->size())) {
                errors.add(ip, "vertex index " + ji.dump() + " out of range (the mesh has " +
                                   std::to_string(varr->size()) + " vertices)");
                ok = false;
                continue;
            }
            face.push_back(static_cast<std::uint32_t>(idx));
        }
        if (ok) mesh.add_face(face);
    }
    if (!ok) return std::nullopt;
    return mesh;
}

/// OBJ text: counted now (a scan for `v` and `f` lines), parsed by the task.
std::optional<MeshSource> read_obj_object(ObjectReader& r, Budget& budget) {
    auto text = r.string("text", kMaxObjText);
    if (!text) return std::nullopt;
    const core::ObjCounts counts = core::obj_counts(*text);
    if (!budget.take({counts.positions, counts.faces}, r.ptr("text"), r.errors())) return std::nullopt;
    return [text = std::make_shared<const std::string>(std::move(*text)),
            pointer = r.ptr("text")]() -> std::expected<core::Mesh, Problem> {
        auto mesh = core::parse_obj(*text, kMaxCoordinate);
        if (!mesh)
            return std::unexpected(invalid_field(
                pointer, "line " + std::to_string(mesh.error().line) + ": " + mesh.error().message));
        return std::move(*mesh);
    };
}

/// One object; `material` receives its material name (empty when not given).
std::optional<MeshSource> read_object(const json& value, const std::string& pointer,
                                      Errors& errors, Budget& budget, std::string& material,
                                      glm::dmat4& world_from_model) {
    ObjectReader r(value, pointer, errors);
    if (!r.valid()) return std::nullopt;
    bool ok = true;
    const auto type = r.one_of("type", {"sphere", "box", "cylinder", "torus", "plane", "mesh", "obj"});
    if (const json* m = r.find("material")) {
        if (!m->is_string() || m->get_ref<const std::string&>().size() > kMaxMaterialName) {
            errors.add(r.ptr("material"), "must be the name of a material (a string)");
            ok = false;
        } else {
            material = m->get<std::string>();
        }
    }
    if (const json* t = r.find("transform")) {
        if (auto steps = read_transform_list(*t, r.ptr("transform"), errors))
            world_from_model = core::compose(*steps);
        else
            ok = false;
    }
    std::optional<MeshSource> mesh;
    if (type) {
        const std::string& t = *type;
        const auto center = (t == "mesh" || t == "obj") ? std::optional<glm::dvec3>(glm::dvec3(0.0))
                                                         : r.vec3("center", glm::dvec3(0.0));
        if (t == "sphere") {
            const auto radius = positive(r, "radius", kMaxCoordinate, 1.0);
            const auto seg = r.integer("segments", 3, kMaxSegments, 32);
            if (center && radius && seg &&
                budget.take(core::sphere_counts(static_cast<int>(*seg)), r.ptr("segments"), errors))
                mesh = [c = *center, rad = *radius, n = static_cast<int>(*seg)]()
                    -> std::expected<core::Mesh, Problem> { return core::sphere_mesh(c, rad, n); };
        } else if (t == "box") {
            const auto size = read_size(r, "size", 3, 2.0);
            if (center && size && budget.take(core::box_counts(), pointer, errors))
                mesh = [c = *center, sz = *size]() -> std::expected<core::Mesh, Problem> {
                    return core::box_mesh(c, sz);
                };
        } else if (t == "cylinder") {
            const auto radius = positive(r, "radius", kMaxCoordinate, 1.0);
            const auto height = positive(r, "height", kMaxCoordinate, 2.0);
            const auto seg = r.integer("segments", 3, kMaxSegments, 32);
            if (center && radius && height && seg &&
                budget.take(core::cylinder_counts(static_cast<int>(*seg)), r.ptr("segments"), errors))
                mesh = [c = *center, rad = *radius, h = *height, n = static_cast<int>(*seg)]()
                    -> std::expected<core::Mesh, Problem> {
                    return core::cylinder_mesh(c, rad, h, n);
                };
        } else if (t == "torus") {
            const auto major = positive(r, "major_radius", kMaxCoordinate, 1.0);
            const auto minor = positive(r, "minor_radius", kMaxCoordinate, 0.25);
            const auto seg = r.integer("segments", 3, kMaxSegments, 32);
            const auto rings = r.integer("rings", 3, kMaxSegments, 16);
            if (center && major && minor && seg && rings &&
                budget.take(core::torus_counts(static_cast<int>(*seg), static_cast<int>(*rings)),
                            r.ptr("segments"), errors))
                mesh = [c = *center, a = *major, b = *minor, n = static_cast<int>(*seg),
                        m = static_cast<int>(*rings)]() -> std::expected<core::Mesh, Problem> {
                    return core::torus_mesh(c, a, b, n, m);
                };
        } else if (t == "plane") {
            const auto size = read_size(r, "size", 2, 2.0);
            if (center && size && budget.take(core::plane_counts(), pointer, errors))
                mesh = [c = *center, sx = size->x, sz = size->z]()
                    -> std::expected<core::Mesh, Problem> { return core::plane_mesh(c, sx, sz); };
        } else if (t == "mesh") {
            // Read now (validation walks every index anyway); the task copies it per run.
            if (auto m = read_mesh_object(r, budget)) {
                mesh = [shared = std::make_shared<const core::Mesh>(std::move(*m))]()
                    -> std::expected<core::Mesh, Problem> { return *shared; };
            }
        } else {
            mesh = read_obj_object(r, budget);
        }
    }
    r.finish();
    if (!ok || !mesh) return std::nullopt;
    return mesh;
}

}  // namespace

Prepared prepare_render(const json& body, const Limits& limits) {
    Errors errors;
    ObjectReader r(body, "", errors);
    if (!r.valid()) return std::unexpected(errors.problem());
    core::Scene scene;
    core::RenderOptions options;

    // ---- Canvas: limits first, so an oversized canvas is a 413 -----------------------------
    const auto width = r.integer("width", 1, 1'000'000'000'000'000);
    const auto height = r.integer("height", 1, 1'000'000'000'000'000);
    if (width && *width > limits.max_dimension)
        errors.add_limit(r.ptr("width"), "over the limit of " + std::to_string(limits.max_dimension));
    if (height && *height > limits.max_dimension)
        errors.add_limit(r.ptr("height"), "over the limit of " + std::to_string(limits.max_dimension));
    if (width && height && *width <= limits.max_dimension && *height <= limits.max_dimension &&
        *width * *height > limits.max_pixels)
        errors.add_limit(r.ptr("width"), "width * height = " + std::to_string(*width * *height) +
                                             " pixels, over the limit of " +
                                             std::to_string(limits.max_pixels));
    if (width) scene.width = static_cast<int>(std::min<long long>(*width, limits.max_dimension));
    if (height) scene.height = static_cast<int>(std::min<long long>(*height, limits.max_dimension));

    if (auto v = r.color("background", glm::dvec3(0.0))) scene.background = *v;
    if (auto cam = read_camera(r.find("camera"), r.ptr("camera"), errors)) scene.camera = *cam;
    if (const json* a = r.find("ambient")) {
        if (auto v = read_vec3(*a, r.ptr("ambient"), errors, 0.0, kMaxIntensity)) scene.ambient = *v;
    } else {
        scene.ambient = glm::dvec3(0.2);
    }
    if (const json* lights = r.find("lights")) {
        if (const json* arr = read_array(*lights, r.ptr("lights"), errors)) {
            if (arr->size() > 1024) errors.add_limit(r.ptr("lights"), "at most 1024 lights");
            else
                for (std::size_t i = 0; i < arr->size(); ++i)
                    if (auto l = read_light((*arr)[i], pointer_join(r.ptr("lights"), i), errors))
                        scene.lights.push_back(*l);
        }
    }
    if (const json* att = r.find("attenuation")) {
        ObjectReader ar(*att, r.ptr("attenuation"), errors);
        if (ar.valid()) {
            if (auto v = ar.boolean("enabled", false)) scene.attenuation = *v;
            if (auto v = positive(ar, "k", kMaxCoordinate, 1.0)) scene.attenuation_k = *v;
            ar.finish();
        }
    }

    // ---- Materials by name --------------------------------------------------------------
    std::map<std::string, std::uint32_t, std::less<>> material_index;
    const json* materials = r.find("materials");
    if (materials) {
        const std::string mp = r.ptr("materials");
        if (!materials->is_object()) {
            errors.add(mp, "must be an object of named materials, got " + type_phrase(*materials));
        } else if (materials->size() > 4096) {
            errors.add_limit(mp, "at most 4096 materials");
        } else {
            for (auto it = materials->begin(); it != materials->end(); ++it) {
                if (auto m = read_material(it.value(), pointer_join(mp, it.key()), errors)) {
                    material_index.emplace(it.key(), static_cast<std::uint32_t>(scene.materials.size()));
                    scene.materials.push_back(std::move(*m));
                } else {
                    material_index.emplace(it.key(), 0);  // reported; keeps names resolvable
                }
            }
        }
    }
    std::optional<std::uint32_t> default_index;

    // ---- Objects ---------------------------------------------------------------------------
    Budget budget{limits};
    std::vector<PendingObject> pending;
    if (const json* objects = r.find("objects")) {
        const std::string op = r.ptr("objects");
        if (const json* arr = read_array(*objects, op, errors)) {
            for (std::size_t i = 0; i < arr->size() && !budget.exceeded; ++i) {
                const std::string ip = pointer_join(op, i);
                std::string material;
                glm::dmat4 world_from_model(1.0);
                auto mesh = read_object((*arr)[i], ip, errors, budget, material, world_from_model);
                std::uint32_t index = 0;
                bool material_ok = true;
                if (materials) {
                    if (material.empty() && (*arr)[i].is_object()) {
                        errors.add(pointer_join(ip, "material"),
                                   "is required when `materials` is given");
                        material_ok = false;
                    } else if (!material.empty()) {
                        auto it = material_index.find(material);
                        if (it == material_index.end()) {
                            errors.add(pointer_join(ip, "material"),
                                       "unknown material \"" + material.substr(0, 64) + "\"");
                            material_ok = false;
                        } else {
                            index = it->second;
                        }
                    }
                } else if (!material.empty()) {
                    errors.add(pointer_join(ip, "material"),
                               "unknown material \"" + material.substr(0, 64) +
                                   "\" (the request has no `materials`)");
                    material_ok = false;
                } else {
                    if (!default_index) {
                        default_index = static_cast<std::uint32_t>(scene.materials.size());
                        scene.materials.push_back(default_material());
                    }
                    index = *default_index;
                }
                if (mesh && material_ok && errors.empty())
                    pending.push_back({std::move(*mesh), world_from_model, index});
            }
        }
    }

    // ---- Options -------------------------------------------------------------------------
    if (auto v = r.one_of("shading", {"flat", "gouraud", "phong"}, "phong"))
        options.shading = *v == "flat" ? core::Shading::kFlat
                          : *v == "gouraud" ? core::Shading::kGouraud
                                            : core::Shading::kPhong;
    if (auto v = r.one_of("fill", {"parity", "seed"}, "parity"))
        options.fill = *v == "seed" ? core::FaceFill::kSeed : core::FaceFill::kParity;
    if (auto v = r.integer("connectivity", 4, 8, 4)) {
        if (*v != 4 && *v != 8) errors.add(r.ptr("connectivity"), "must be 4 or 8");
        options.connectivity = static_cast<int>(*v);
    }
    if (auto v = r.boolean("cull_backfaces", true)) options.cull_backfaces = *v;
    if (auto v = positive(r, "gamma", 10.0, 1.0)) options.gamma = *v;
    r.finish();
    if (!errors.empty()) return std::unexpected(errors.problem());
    return std::make_unique<RenderTask>(std::move(scene), std::move(pending), options,
                                        budget.vertices, budget.faces);
}

}  // namespace shadelab::api
