// The renderer's benchmarks (Google Benchmark): a 1024x1024 frame of a UV sphere of about 20k and
// 200k triangles, one point light, ambient + diffuse + specular (n = 32), flat / Gouraud / Phong,
// on 1 and 2 threads; and the PNG encoding of such a frame. Names pair with a reference
// renderer's as `gouraud_200k_t2/shadelab` (see examples/render/README.md for the figures).
//
// When Mesa's OSMesa is found at configure time (optional: libosmesa6-dev), the same mesh is also
// drawn by Mesa's software OpenGL (llvmpipe) in this binary, with GLSL programs that compute
// shadelab's illumination model for flat, Gouraud and Phong shading, as `*_t2/llvmpipe`
// (LP_NUM_THREADS=2), so the ratio is measured in one run. Each llvmpipe benchmark first
// compares one read-back frame with shadelab's by PSNR and fails below kMinPsnrDb.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <expected>
#include <limits>
#include <optional>
#include <vector>

#ifdef SHADELAB_HAVE_OSMESA
#define GL_GLEXT_PROTOTYPES
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <glm/gtc/type_ptr.hpp>
#endif

#include <string>

#include "api/png_codec.h"
#include "bench/oiio_png.h"
#include "core/common/run_control.h"
#include "core/geometry/mesh.h"
#include "core/geometry/primitives.h"
#include "core/common/thread_pool.h"
#include "core/render/render_arena.h"
#include "core/render/renderer.h"

namespace {

using namespace shadelab;

/// The benchmark scene: a triangulated UV sphere filling most of a 1024x1024 frame.
core::Scene sphere_scene(int segments) {
    core::Scene scene;
    scene.width = scene.height = 1024;
    scene.camera.eye = {0, 0, 3};
    scene.camera.fov_y_rad = 45.0 * 3.14159265358979323846 / 180.0;
    scene.ambient = glm::dvec3(0.1);
    scene.lights = {core::Light{core::LightType::kPoint, {3, 4, 5}, {}, {1, 1, 1}}};
    core::Material m;
    m.ka = glm::dvec3(1.0);
    m.kd = {0.7, 0.4, 0.3};
    m.ks = 0.5;
    m.shininess = 32;
    scene.materials = {m};
    scene.objects = {core::SceneObject{
        core::triangulate_fan(core::sphere_mesh({0, 0, 0}, 1.0, segments)), glm::dmat4(1.0), 0}};
    return scene;
}

void bm_render(benchmark::State& state, int segments, core::Shading shading, int threads) {
    const core::Scene scene = sphere_scene(segments);
    // As the server runs renders: one pool made once (none for one thread) and one arena.
    core::InlineExecutor one_thread;
    std::optional<core::ThreadPool> pool;
    if (threads > 1) pool.emplace(static_cast<std::size_t>(threads));
    core::RenderArena arena;
    core::RenderOptions options;
    options.shading = shading;
    options.executor = pool ? static_cast<core::Executor*>(&*pool) : &one_thread;
    options.arena = &arena;
    std::int64_t pixels = 0;
    for (auto _ : state) {
        core::RunControl control;
        auto r = core::render(scene, options, control);
        if (!r) {
            state.SkipWithError("render failed");
            return;
        }
        pixels = r->stats.pixels_shaded;
        benchmark::DoNotOptimize(r->image.rgb.data());
    }
    state.counters["triangles"] = static_cast<double>(scene.objects[0].mesh.face_count());
    state.counters["pixels_shaded"] = static_cast<double>(pixels);
}

/// PNG encoding of the 20k Gouraud frame with the service's default options (`/shadelab`), and
/// with the encoder it replaced at the same level and filter (`/oiio_zlib`: OpenImageIO, libpng,
/// zlib level 1, no row filter).
/// The frame's PNG: api::encode_png's default (level 1's bands on the calling thread, or on a
/// pool of `threads` when > 0), or the previous encoder (OIIO + zlib, level 1, unfiltered).
void bm_png(benchmark::State& state, bool previous_encoder, int threads) {
    const core::Scene scene = sphere_scene(142);
    core::RunControl control;
    core::RenderOptions options;
    options.shading = core::Shading::kGouraud;
    auto r = core::render(scene, options, control);
    if (!r) {
        state.SkipWithError("render failed");
        return;
    }
    const api::PngOptions png_options;
    std::optional<core::ThreadPool> pool;
    if (threads > 0) pool.emplace(static_cast<std::size_t>(threads));
    std::size_t bytes = 0;
    for (auto _ : state) {
        bytes = previous_encoder
                    ? bench::encode_png_oiio(r->image, 1, bench::libpng_filter_bit(api::PngFilter::kNone))
                          .size()
                    : api::encode_png(r->image, png_options, pool ? &*pool : nullptr).size();
        benchmark::DoNotOptimize(bytes);
    }
    state.counters["bytes"] = static_cast<double>(bytes);
}

#ifdef SHADELAB_HAVE_OSMESA

// ---- The same frames through llvmpipe ---------------------------------------------------------
// GLSL shaders that compute shadelab's model (core/shading/illumination.h) in world space:
// I = Ia·Ka + Ip·(Kd (N·L) + Ks (R·V)^n), R = 2 (N·L) N − L, nothing from a light behind the
// surface, V towards the eye, no attenuation (the benchmark scene has none). Like shadelab:
// flat lights each face once, at its centroid with its unit face normal (a geometry shader: the
// three corners are the primitive's, the normal their cross product, which is Newell's for a
// triangle); Gouraud lights the vertices and interpolates the colours; Phong interpolates world
// positions and normals and lights every pixel; interpolation is linear in screen space
// (`noperspective`), as the lecture's methods and shadelab do.

/// The illumination model, shared by the three programs.
constexpr const char* kIlluminate = R"(
uniform vec3 eye, light_position, light_intensity, ambient_ka, kd;
uniform float ks, shininess;
vec3 illuminate(vec3 p, vec3 n) {
  vec3 c = ambient_ka;
  vec3 l = normalize(light_position - p);
  float nl = dot(n, l);
  if (nl > 0.0) {
    vec3 v = normalize(eye - p);
    vec3 r = 2.0 * nl * n - l;
    float rv = dot(r, v);
    float specular = rv > 0.0 ? ks * pow(rv, shininess) : 0.0;
    c += light_intensity * (kd * nl + specular);
  }
  return c;
}
)";

constexpr const char* kVersion = "#version 150 compatibility\n";

/// A GLSL program of `shading`, or the compile / link log.
std::expected<GLuint, std::string> build_program(core::Shading shading) {
    std::string vs = kVersion, gs, fs = kVersion;
    vs += "uniform mat4 clip_from_world;\nin vec3 position_world;\nin vec3 normal_world;\n";
    switch (shading) {
    case core::Shading::kFlat:
        vs += R"(out vec3 p_world;
void main() { p_world = position_world; gl_Position = clip_from_world * vec4(position_world, 1.0); })";
        gs = std::string(kVersion) + kIlluminate + R"(
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;
in vec3 p_world[];
flat out vec3 color;
void main() {
  vec3 n = normalize(cross(p_world[1] - p_world[0], p_world[2] - p_world[0]));
  vec3 c = illuminate((p_world[0] + p_world[1] + p_world[2]) / 3.0, n);
  for (int i = 0; i < 3; ++i) { color = c; gl_Position = gl_in[i].gl_Position; EmitVertex(); }
  EndPrimitive();
})";
        fs += "flat in vec3 color;\nvoid main() { gl_FragColor = vec4(color, 1.0); }";
        break;
    case core::Shading::kGouraud:
        vs += kIlluminate;
        vs += R"(noperspective out vec3 color;
void main() { color = illuminate(position_world, normalize(normal_world));
              gl_Position = clip_from_world * vec4(position_world, 1.0); })";
        fs += "noperspective in vec3 color;\nvoid main() { gl_FragColor = vec4(color, 1.0); }";
        break;
    case core::Shading::kPhong:
        vs += R"(noperspective out vec3 p_world; noperspective out vec3 n_world;
void main() { p_world = position_world; n_world = normal_world;
              gl_Position = clip_from_world * vec4(position_world, 1.0); })";
        fs += kIlluminate;
        fs += R"(noperspective in vec3 p_world; noperspective in vec3 n_world;
void main() { gl_FragColor = vec4(illuminate(p_world, normalize(n_world)), 1.0); })";
        break;
    }
    std::string log;
    auto compile = [&log](GLenum type, const std::string& text, const char* what) -> GLuint {
        const GLuint shader = glCreateShader(type);
        const char* src = text.c_str();
        glShaderSource(shader, 1, &src, nullptr);
        glCompileShader(shader);
        GLint ok = GL_FALSE;
        glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
        if (ok != GL_TRUE) {
            char info[4096] = {};
            glGetShaderInfoLog(shader, sizeof info, nullptr, info);
            log += std::string(what) + " shader does not compile: " + info;
            glDeleteShader(shader);
            return 0;
        }
        return shader;
    };
    const GLuint program = glCreateProgram();
    std::vector<GLuint> shaders = {compile(GL_VERTEX_SHADER, vs, "vertex"),
                                   compile(GL_FRAGMENT_SHADER, fs, "fragment")};
    if (!gs.empty()) shaders.push_back(compile(GL_GEOMETRY_SHADER, gs, "geometry"));
    for (GLuint sh : shaders)
        if (sh != 0) glAttachShader(program, sh);
    glBindAttribLocation(program, 0, "position_world");
    glBindAttribLocation(program, 1, "normal_world");
    if (log.empty()) {
        glLinkProgram(program);
        GLint ok = GL_FALSE;
        glGetProgramiv(program, GL_LINK_STATUS, &ok);
        if (ok != GL_TRUE) {
            char info[4096] = {};
            glGetProgramInfoLog(program, sizeof info, nullptr, info);
            log = std::string("program does not link: ") + info;
        }
    }
    for (GLuint sh : shaders)
        if (sh != 0) glDeleteShader(sh);  // flagged; freed with the program
    if (!log.empty()) {
        glDeleteProgram(program);
        return std::unexpected(log);
    }
    return program;
}

/// An OSMesa context drawing the benchmark scene with one of the programs above.
class GlRenderer {
public:
    GlRenderer(const core::Scene& scene, core::Shading shading) : scene_(scene) {
        const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24,
                               OSMESA_PROFILE, OSMESA_COMPAT_PROFILE, 0};
        context_ = OSMesaCreateContextAttribs(attribs, nullptr);
        if (!context_) {
            error_ = "no OSMesa context";
            return;
        }
        buffer_.resize(static_cast<std::size_t>(scene.width) * scene.height * 4);
        if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, scene.width,
                               scene.height)) {
            error_ = "OSMesaMakeCurrent failed";
            return;
        }
        renderer_ = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
        auto program = build_program(shading);
        if (!program) {
            error_ = program.error();
            return;
        }
        program_ = *program;

        // The mesh in two buffers (world = model space: the object's transform is the identity).
        const core::Mesh& mesh = scene.objects[0].mesh;
        std::vector<float> positions, normals;
        for (const auto& p : mesh.positions)
            positions.insert(positions.end(), {float(p.x), float(p.y), float(p.z)});
        for (const auto& n : mesh.normals) normals.insert(normals.end(), {float(n.x), float(n.y), float(n.z)});
        const std::vector<unsigned> indices(mesh.indices.begin(), mesh.indices.end());
        index_count_ = static_cast<GLsizei>(indices.size());
        glGenBuffers(3, buffers_);
        glBindBuffer(GL_ARRAY_BUFFER, buffers_[0]);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(positions.size() * 4), positions.data(), GL_STATIC_DRAW);
        glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
        glEnableVertexAttribArray(0);
        glBindBuffer(GL_ARRAY_BUFFER, buffers_[1]);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(normals.size() * 4), normals.data(), GL_STATIC_DRAW);
        glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
        glEnableVertexAttribArray(1);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers_[2]);
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(indices.size() * 4), indices.data(),
                     GL_STATIC_DRAW);

        // Camera, light and material as uniforms.
        glUseProgram(program_);
        const core::Camera& cam = scene.camera;
        const glm::mat4 clip_from_world(core::clip_from_view(cam, scene.width, scene.height) *
                                        core::view_from_world(cam));
        glUniformMatrix4fv(glGetUniformLocation(program_, "clip_from_world"), 1, GL_FALSE,
                           glm::value_ptr(clip_from_world));
        const core::Light& light = scene.lights[0];
        const core::Material& m = scene.materials[0];
        auto vec3 = [&](const char* name, const glm::dvec3& v) {
            glUniform3f(glGetUniformLocation(program_, name), float(v.x), float(v.y), float(v.z));
        };
        vec3("eye", cam.eye);
        vec3("light_position", light.position);
        vec3("light_intensity", light.intensity);
        vec3("ambient_ka", scene.ambient * m.ka);
        vec3("kd", m.kd);
        glUniform1f(glGetUniformLocation(program_, "ks"), float(m.ks));
        glUniform1f(glGetUniformLocation(program_, "shininess"), float(m.shininess));
        glViewport(0, 0, scene.width, scene.height);
        glClearColor(float(scene.background.x), float(scene.background.y), float(scene.background.z), 1);
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LESS);
        glEnable(GL_CULL_FACE);  // back faces (clockwise on screen), as shadelab culls them
        if (glGetError() != GL_NO_ERROR) error_ = "GL setup failed";
    }
    ~GlRenderer() {
        if (!context_) return;
        if (program_ != 0) {
            glDeleteBuffers(3, buffers_);
            glDeleteProgram(program_);
        }
        OSMesaDestroyContext(context_);
    }
    GlRenderer(const GlRenderer&) = delete;
    GlRenderer& operator=(const GlRenderer&) = delete;

    /// Empty when the context and the program are ready, else why not.
    [[nodiscard]] const std::string& error() const { return error_; }
    [[nodiscard]] const std::string& name() const { return renderer_; }

    /// One frame, finished.
    void draw() {
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        glDrawElements(GL_TRIANGLES, index_count_, GL_UNSIGNED_INT, nullptr);
        glFinish();
    }

    /// The last frame as an 8-bit RGB image, top row first (OSMesa's buffer is bottom-up).
    [[nodiscard]] core::Image8 frame() const {
        core::Image8 image(scene_.width, scene_.height);
        for (int y = 0; y < scene_.height; ++y)
            for (int x = 0; x < scene_.width; ++x) {
                const unsigned char* p =
                    buffer_.data() + (std::size_t(scene_.height - 1 - y) * scene_.width + x) * 4;
                image.set(x, y, {p[0], p[1], p[2]});
            }
        return image;
    }

private:
    const core::Scene& scene_;
    OSMesaContext context_ = nullptr;
    std::vector<unsigned char> buffer_;
    std::string renderer_, error_;
    GLuint program_ = 0;
    GLuint buffers_[3] = {};
    GLsizei index_count_ = 0;
};

/// PSNR (dB) of two RGB images of one size over all channels; infinity when equal.
double psnr(const core::Image8& a, const core::Image8& b) {
    double sum = 0;
    for (std::size_t i = 0; i < a.rgb.size(); ++i) {
        const double d = double(a.rgb[i]) - double(b.rgb[i]);
        sum += d * d;
    }
    if (sum == 0) return std::numeric_limits<double>::infinity();
    return 10.0 * std::log10(255.0 * 255.0 / (sum / double(a.rgb.size())));
}

/// Below this PSNR against shadelab's frame, llvmpipe is not drawing the same picture and its
/// benchmark fails. Measured on the benchmark scenes (bench/README.md): 79-99 dB at 20k
/// triangles, 65 dB at 200k (float against double, and the two rasterizers' tie rules on the
/// many shared edges). 45 dB is an RMS error of 1.4 levels of 255 over the whole frame, 20 dB
/// below the lowest measured: a different model (Blinn's half vector for R·V, one vertex's
/// colour for a flat face) moves whole highlights and faces by far more.
constexpr double kMinPsnrDb = 45.0;

void bm_llvmpipe(benchmark::State& state, int segments, core::Shading shading) {
    const core::Scene scene = sphere_scene(segments);
    GlRenderer gl(scene, shading);
    if (!gl.error().empty()) {
        std::fprintf(stderr, "llvmpipe benchmark setup failed: %s\n", gl.error().c_str());
        state.SkipWithError(gl.error().c_str());
        return;
    }
    // The same work: one read-back frame against shadelab's.
    gl.draw();
    core::RenderOptions options;
    options.shading = shading;
    core::RunControl control;
    const auto reference = core::render(scene, options, control);
    if (!reference) {
        state.SkipWithError("shadelab's reference frame failed");
        return;
    }
    const double db = psnr(gl.frame(), reference->image);
    if (!(db >= kMinPsnrDb)) {
        const std::string why = "llvmpipe's frame is not shadelab's: PSNR " + std::to_string(db) +
                                " dB < " + std::to_string(kMinPsnrDb) + " dB";
        std::fprintf(stderr, "llvmpipe benchmark setup failed: %s\n", why.c_str());
        state.SkipWithError(why.c_str());
        return;
    }
    for (auto _ : state) gl.draw();
    state.SetLabel(gl.name());
    state.counters["triangles"] = static_cast<double>(scene.objects[0].mesh.face_count());
    state.counters["psnr_db"] = db;
}

#endif  // SHADELAB_HAVE_OSMESA

/// Segments giving about 20k and 200k triangles (segments^2 - segments after triangulation).
constexpr struct {
    const char* name;
    int segments;
} kSizes[] = {{"20k", 142}, {"200k", 448}};

constexpr struct {
    const char* name;
    core::Shading shading;
} kShadings[] = {{"flat", core::Shading::kFlat},
                 {"gouraud", core::Shading::kGouraud},
                 {"phong", core::Shading::kPhong}};

int register_all() {
    for (const auto& size : kSizes)
        for (const auto& shading : kShadings)
            for (int threads : {1, 2}) {
                const std::string name = std::string(shading.name) + "_" + size.name + "_t" +
                                         std::to_string(threads) + "/shadelab";
                benchmark::RegisterBenchmark(name.c_str(), bm_render, size.segments, shading.shading,
                                             threads)
                    ->Unit(benchmark::kMillisecond)
                    ->UseRealTime();
            }
#ifdef SHADELAB_HAVE_OSMESA
    // llvmpipe reads its thread count when the first context is made: 2 unless LP_NUM_THREADS
    // is set (LP_NUM_THREADS=1 gives the pairs of the one-thread renders), named after it.
    setenv("LP_NUM_THREADS", "2", 0);
    const std::string lp_threads = std::to_string(std::atoi(std::getenv("LP_NUM_THREADS")));
    for (const auto& size : kSizes)
        for (const auto& shading : kShadings) {
            const std::string name =
                std::string(shading.name) + "_" + size.name + "_t" + lp_threads + "/llvmpipe";
            benchmark::RegisterBenchmark(name.c_str(), bm_llvmpipe, size.segments, shading.shading)
                ->Unit(benchmark::kMillisecond)
                ->UseRealTime();
        }
#endif
    benchmark::RegisterBenchmark("png_encode_render_1024/shadelab", bm_png, false, 0)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark("png_encode_render_1024/shadelab_2t", bm_png, false, 2)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark("png_encode_render_1024/oiio_zlib", bm_png, true, 0)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    return 0;
}

const int kRegistered = register_all();

}  // namespace

