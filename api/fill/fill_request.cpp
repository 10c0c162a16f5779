/// \file
/// POST /v1/fill: validation (api/json_reader.h, every error with its JSON pointer) and the Task
/// that runs core::fill_scene and reports stats.

#include "api/fill/fill_request.h"

#include <chrono>
#include <climits>
#include <cmath>
#include <string>

#include "api/fill/fill_steps.h"
#include "api/json_reader.h"
#include "api/prepare_by_kind.h"
#include "api/png_codec.h"
#include "core/raster/outline.h"

namespace shadelab::api {
namespace {

using core::Rgb8;

Rgb8 to_rgb8(const glm::dvec3& c) {
    return {core::quantize(c.x), core::quantize(c.y), core::quantize(c.z)};
}

std::string rgb_text(Rgb8 c) {
    return "[" + std::to_string(c[0]) + ", " + std::to_string(c[1]) + ", " + std::to_string(c[2]) +
           "] (bytes)";
}

/// Adds the errors of a problem (a failed PNG decode) to `errors`, keeping 413 as a limit.
void merge(const Problem& p, const std::string& pointer, Errors& errors) {
    if (p.errors.empty()) {
        if (p.status == 413)
            errors.add_limit(pointer, p.detail);
        else
            errors.add(pointer, p.detail);
        return;
    }
    for (const FieldError& e : p.errors) {
        if (p.status == 413)
            errors.add_limit(e.pointer, e.message);
        else
            errors.add(e.pointer, e.message);
    }
}

/// A canvas side: an integer >= 1; over the limit is a 413.
std::optional<int> read_dimension(ObjectReader& r, std::string_view key, const Limits& limits) {
    const json* v = r.find(key);
    if (v == nullptr) return std::nullopt;
    const auto n = read_integer(*v, r.ptr(key), r.errors(), 1, LLONG_MAX);
    if (!n) return std::nullopt;
    if (*n > limits.max_dimension) {
        r.errors().add_limit(r.ptr(key), "must be at most " + std::to_string(limits.max_dimension) +
                                             ", got " + std::to_string(*n));
        return std::nullopt;
    }
    return static_cast<int>(*n);
}

/// A seed: [i, j] integer pixel indices.
std::optional<glm::ivec2> read_seed(const json& v, const std::string& pointer, Errors& errors) {
    if (!v.is_array() || v.size() != 2) {
        errors.add(pointer,
                   "must be [i, j], two integer pixel indices, got " +
                       (v.is_array() ? std::to_string(v.size()) + " elements" : type_phrase(v)));
        return std::nullopt;
    }
    const auto i =
        read_integer(v[0], pointer_join(pointer, std::size_t{0}), errors, INT_MIN, INT_MAX);
    const auto j =
        read_integer(v[1], pointer_join(pointer, std::size_t{1}), errors, INT_MIN, INT_MAX);
    if (!i || !j) return std::nullopt;
    return glm::ivec2{static_cast<int>(*i), static_cast<int>(*j)};
}

bool on_canvas(glm::ivec2 p, int w, int h) { return p.x >= 0 && p.y >= 0 && p.x < w && p.y < h; }

std::string canvas_text(int w, int h) {
    return "must be on the canvas: i in 0.." + std::to_string(w - 1) + ", j in 0.." +
           std::to_string(h - 1);
}

/// Counts vertices and shapes before anything is read, so the limits hold before any work.
bool check_shape_counts(const json& shapes, const Limits& limits, Errors& errors) {
    if (!shapes.is_array()) return true;  // reported when read
    if (static_cast<std::int64_t>(shapes.size()) > limits.max_faces) {
        errors.add_limit("/shapes", "has " + std::to_string(shapes.size()) +
                                        " shapes, over the limit of " +
                                        std::to_string(limits.max_faces));
        return false;
    }
    std::int64_t vertices = 0;
    for (const json& s : shapes) {
        if (!s.is_object()) continue;
        const auto it = s.find("contours");
        if (it == s.end() || !it->is_array()) continue;
        for (const json& c : *it)
            if (c.is_array()) vertices += static_cast<std::int64_t>(c.size());
    }
    if (vertices > limits.max_vertices) {
        errors.add_limit("/shapes", "has " + std::to_string(vertices) +
                                        " vertices, over the limit of " +
                                        std::to_string(limits.max_vertices));
        return false;
    }
    return true;
}

std::optional<std::vector<core::Contour>> read_contours(ObjectReader& sr) {
    const json* v = sr.require("contours");
    if (v == nullptr) return std::nullopt;
    const std::string p = sr.ptr("contours");
    if (!read_array(*v, p, sr.errors(), 1)) return std::nullopt;
    std::vector<core::Contour> contours;
    contours.reserve(v->size());
    bool ok = true;
    for (std::size_t c = 0; c < v->size(); ++c) {
        const json& cj = (*v)[c];
        const std::string cp = pointer_join(p, c);
        if (!read_array(cj, cp, sr.errors())) {
            ok = false;
            continue;
        }
        core::Contour contour;
        contour.reserve(cj.size());
        for (std::size_t k = 0; k < cj.size(); ++k) {
            const auto vtx =
                read_vec2(cj[k], pointer_join(cp, k), sr.errors(), -kMaxCoordinate, kMaxCoordinate);
            if (vtx)
                contour.push_back(*vtx);
            else
                ok = false;
        }
        contours.push_back(std::move(contour));
    }
    if (!ok) return std::nullopt;
    return contours;
}

/// A fill request validated the way the I/O thread validates it: the scene (its canvas from
/// the uploaded image's header, when there is one) and that image's base64 text, checked
/// (check_png_base64) but not decoded.
struct ParsedFill {
    core::FillScene scene;
    std::optional<std::string> image;
};

/// Decodes the uploaded image into `scene` and checks what only its pixels tell: no seed on a
/// boundary-colour pixel (boundary region). The problem names /image or the seed.
std::optional<Problem> attach_image(core::FillScene& scene, std::string_view text,
                                    const Limits& limits) {
    auto decoded = decode_png_base64(text, limits, "/image");
    Errors errors;
    if (!decoded) {
        merge(decoded.error(), "/image", errors);
        return errors.problem();
    }
    if (scene.region == core::FillRegion::kBoundary) {
        // Every seed passed validation (or the request was refused), so scene.seeds holds the
        // request's seeds in order and k is the seed's index in the request.
        for (std::size_t k = 0; k < scene.seeds.size(); ++k)
            if (decoded->at(scene.seeds[k].x, scene.seeds[k].y) == scene.boundary_color)
                errors.add(pointer_join("/seeds", k),
                           "is on a boundary-colour pixel " + rgb_text(scene.boundary_color));
    }
    if (!errors.empty()) return errors.problem();
    scene.image = std::move(*decoded);
    return std::nullopt;
}

/// Runs a validated fill. An uploaded image is decoded here, on the worker.
class FillTask : public Task {
  public:
    FillTask(ParsedFill parsed, bool steps, const Limits& limits)
        : scene_(std::move(parsed.scene)),
          image_(std::move(parsed.image)),
          steps_(steps),
          limits_(limits) {}

    std::expected<Output, Problem> run(core::RunControl& control) const override {
        const auto start = std::chrono::steady_clock::now();
        core::FillScene with_image;
        const core::FillScene* scene = &scene_;
        if (image_) {
            with_image = scene_;
            if (auto p = attach_image(with_image, *image_, limits_)) return std::unexpected(*p);
            if (control.canceled()) return std::unexpected(canceled_problem());
            scene = &with_image;
        }
        ImageOutput out;
        std::optional<StepsRecorder> recorder;
        if (steps_) recorder.emplace(*scene);
        const auto r = core::fill_scene(*scene, out.image, &control,
                                        recorder ? &*recorder : nullptr);
        if (!r) {
            if (r.error().code == core::ErrorCode::kCanceled)
                return std::unexpected(canceled_problem());
            return std::unexpected(invalid_field("", r.error().message));
        }
        control.set_progress(1.0);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count();
        const bool seed = scene->algorithm == core::FillAlgorithm::kSeed;
        out.stats = {{"algorithm", seed ? "seed" : "parity"},
                     {"pixels_filled", r->pixels_filled},
                     {"spans", r->spans},
                     {"time_ms", ms}};
        if (seed) {
            out.stats["seed_method"] =
                scene->seed_options.method == core::SeedFillMethod::kSpan ? "span" : "stack";
            out.stats["connectivity"] = static_cast<int>(scene->seed_options.connectivity);
            out.stats["largest_stack"] = r->largest_stack;
            out.stats["pushes"] = r->pushes;
            if (scene->image) {
                out.stats["seeds"] = scene->seeds.size();
                out.stats["seeds_skipped"] = r->seeds_skipped;
            } else {
                out.stats["shapes"] = scene->shapes.size();
                out.stats["seeds_chosen"] = r->seeds_chosen;
                out.stats["shapes_unfilled"] = r->shapes_unfilled;
            }
        } else {
            out.stats["shapes"] = scene->shapes.size();
            out.stats["edges"] = r->edges;
        }
        if (recorder) {
            if (recorder->overflowed())
                return std::unexpected(too_large(
                    "the steps of this fill pass " + std::to_string(kStepsMaxEvents) +
                        " events (edges, crossings, spans, pushes, pops); draw a smaller canvas "
                        "or fewer shapes",
                    "/visualize"));
            return recorder->document(std::move(out.stats));
        }
        return out;
    }

    [[nodiscard]] std::int64_t pixels() const override {
        return std::int64_t{scene_.width} * scene_.height;
    }

    /// The default (canvas, order, PNG), and with an uploaded image its text and, while it is
    /// decoded, its raw rows and RGB pixels (at most 4 + 3 bytes a pixel).
    [[nodiscard]] std::uint64_t memory_bytes() const override {
        std::uint64_t bytes = Task::memory_bytes();
        if (image_) bytes += image_->size() + static_cast<std::uint64_t>(pixels()) * 8;
        return bytes;
    }

  private:
    core::FillScene scene_;
    std::optional<std::string> image_;
    bool steps_ = false;
    Limits limits_;
};

std::expected<ParsedFill, Problem> parse_fill(const nlohmann::json& body, const Limits& limits);

}  // namespace

std::expected<core::FillScene, Problem> parse_fill_request(const nlohmann::json& body,
                                                           const Limits& limits) {
    auto parsed = parse_fill(body, limits);
    if (!parsed) return std::unexpected(std::move(parsed.error()));
    if (parsed->image)
        if (auto p = attach_image(parsed->scene, *parsed->image, limits)) return std::unexpected(*p);
    return std::move(parsed->scene);
}

namespace {

std::expected<ParsedFill, Problem> parse_fill(const nlohmann::json& body, const Limits& limits) {
    Errors errors;
    ObjectReader r(body, "", errors);
    if (!r.valid()) return std::unexpected(errors.problem());
    core::FillScene scene;
    std::optional<std::string> image_text;
    std::optional<PngSize> image_size;

    // The uploaded image first: its header sets the canvas and is checked against the limits;
    // its pixels are decoded by the task (attach_image), not here.
    if (const json* image = r.find("image")) {
        if (!image->is_string()) {
            errors.add("/image",
                       "must be a PNG as a base64 string, or null, got " + type_phrase(*image));
        } else if (auto size = check_png_base64(image->get_ref<const std::string&>(), limits,
                                                "/image");
                   !size) {
            merge(size.error(), "/image", errors);
        } else {
            image_size = *size;
            image_text = image->get_ref<const std::string&>();
        }
    }
    const bool has_image = r.has("image");

    // Canvas size: limits before anything is allocated.
    const auto width = read_dimension(r, "width", limits);
    const auto height = read_dimension(r, "height", limits);
    bool canvas_ok = false;
    if (image_size) {
        scene.width = image_size->width;
        scene.height = image_size->height;
        canvas_ok = true;
        if (width && *width != scene.width) {
            errors.add("/width", "must match the image's width " + std::to_string(scene.width) +
                                     " (or be left out)");
        }
        if (height && *height != scene.height) {
            errors.add("/height", "must match the image's height " + std::to_string(scene.height) +
                                      " (or be left out)");
        }
    } else if (!has_image) {
        if (!r.has("width")) errors.add("/width", "is required (or give an image)");
        if (!r.has("height")) errors.add("/height", "is required (or give an image)");
        if (width && height) {
            const std::int64_t pixels = std::int64_t{*width} * *height;
            if (pixels > limits.max_pixels) {
                errors.add_limit("/width", "width x height = " + std::to_string(pixels) +
                                               " pixels, over the limit of " +
                                               std::to_string(limits.max_pixels));
            } else {
                scene.width = *width;
                scene.height = *height;
                canvas_ok = true;
            }
        }
    }

    // Modes.
    scene.background = to_rgb8(r.color("background", glm::dvec3(1, 1, 1)).value_or(glm::dvec3(1)));
    const auto algorithm =
        r.one_of("algorithm", {"parity", "seed"}, std::string(has_image ? "seed" : "parity"));
    if (algorithm) {
        scene.algorithm =
            *algorithm == "seed" ? core::FillAlgorithm::kSeed : core::FillAlgorithm::kParity;
        if (has_image && *algorithm == "parity")
            errors.add("/algorithm", "an uploaded image is filled by seed fill: use \"seed\"");
    }
    if (const auto conn = r.integer("connectivity", LLONG_MIN, LLONG_MAX, 4)) {
        if (*conn == 4 || *conn == 8) {
            scene.seed_options.connectivity =
                *conn == 8 ? core::Connectivity::k8 : core::Connectivity::k4;
        } else {
            errors.add("/connectivity", "must be 4 or 8, got " + std::to_string(*conn));
        }
    }
    if (const auto region = r.one_of("region", {"boundary", "interior"}, std::string("boundary")))
        scene.region =
            *region == "interior" ? core::FillRegion::kInterior : core::FillRegion::kBoundary;
    if (const auto m = r.one_of("seed_method", {"span", "stack"}, std::string("span")))
        scene.seed_options.method =
            *m == "stack" ? core::SeedFillMethod::kPixelStack : core::SeedFillMethod::kSpan;
    if (const auto vis =
            r.one_of("visualize", {"result", "order", "steps"}, std::string("result")))
        scene.visualize_order = *vis == "order";
    if (const auto c = r.color("fill_color", glm::dvec3(1, 0, 0))) scene.fill_color = to_rgb8(*c);
    if (const auto c = r.color("boundary_color", glm::dvec3(0, 0, 0)))
        scene.boundary_color = to_rgb8(*c);
    const bool seed_mode = scene.algorithm == core::FillAlgorithm::kSeed;
    const bool boundary = scene.region == core::FillRegion::kBoundary;
    const core::Connectivity outline_conn = core::sealing_outline(scene.seed_options.connectivity);

    // Shapes.
    if (const json* shapes = r.find("shapes")) {
        if (read_array(*shapes, "/shapes", errors) && check_shape_counts(*shapes, limits, errors)) {
            scene.shapes.reserve(shapes->size());
            for (std::size_t i = 0; i < shapes->size(); ++i) {
                ObjectReader sr((*shapes)[i], pointer_join("/shapes", i), errors);
                if (!sr.valid()) continue;
                core::FillShape shape;
                auto contours = read_contours(sr);
                if (const auto c = sr.color("color", glm::dvec3(0, 0, 0)))
                    shape.color = to_rgb8(*c);
                if (const json* oj = sr.find("outline")) {
                    if (const auto o = read_vec3(*oj, sr.ptr("outline"), errors, 0.0, 1.0))
                        shape.outline = to_rgb8(*o);
                }
                if (const json* sj = sr.find("seed")) {
                    const std::string sp = sr.ptr("seed");
                    if (const auto seed = read_seed(*sj, sp, errors)) {
                        if (canvas_ok && !on_canvas(*seed, scene.width, scene.height)) {
                            errors.add(sp, canvas_text(scene.width, scene.height));
                        } else if (seed_mode && boundary && contours && !has_image &&
                                   core::outline_contains(*contours, outline_conn,
                                                          {seed->x, seed->y})) {
                            errors.add(sp,
                                       "is on the shape's outline: a boundary fill needs a "
                                       "seed inside it");
                        } else {
                            shape.seed = *seed;
                        }
                    }
                }
                sr.finish();
                if (contours) shape.contours = std::move(*contours);
                scene.shapes.push_back(std::move(shape));
            }
        }
    }

    // Seeds on the image.
    const json* seeds = has_image ? r.require("seeds") : r.find("seeds");
    if (seeds != nullptr && read_array(*seeds, "/seeds", errors, has_image ? 1 : 0)) {
        if (static_cast<std::int64_t>(seeds->size()) > limits.max_vertices) {
            errors.add_limit("/seeds", "has " + std::to_string(seeds->size()) +
                                           " seeds, over the limit of " +
                                           std::to_string(limits.max_vertices));
        } else {
            for (std::size_t k = 0; k < seeds->size(); ++k) {
                const std::string sp = pointer_join("/seeds", k);
                const auto seed = read_seed((*seeds)[k], sp, errors);
                if (!seed || !image_size) continue;
                // A seed on a boundary-colour pixel is found when the image is decoded.
                if (!on_canvas(*seed, scene.width, scene.height)) {
                    errors.add(sp, canvas_text(scene.width, scene.height));
                } else {
                    scene.seeds.push_back(*seed);
                }
            }
        }
    }
    r.finish();
    if (!errors.empty()) return std::unexpected(errors.problem());
    if (has_image) scene.shapes.clear();  // the image is filled instead of drawing shapes
    return ParsedFill{std::move(scene), std::move(image_text)};
}

}  // namespace

Prepared prepare_fill(const nlohmann::json& body, const Limits& limits) {
    auto parsed = parse_fill(body, limits);
    if (!parsed) return std::unexpected(std::move(parsed.error()));
    const auto vis = body.find("visualize");
    const bool steps = vis != body.end() && *vis == "steps";
    if (steps) {
        const std::int64_t pixels = std::int64_t{parsed->scene.width} * parsed->scene.height;
        if (pixels > kStepsMaxPixels)
            return std::unexpected(too_large(
                "visualize: \"steps\" records a canvas of at most " +
                    std::to_string(kStepsMaxPixels) + " pixels; this one has " +
                    std::to_string(pixels),
                parsed->image ? "/image" : "/width"));
    }
    return std::make_unique<FillTask>(std::move(*parsed), steps, limits);
}

}  // namespace shadelab::api
