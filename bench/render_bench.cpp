// The renderer's benchmarks (Google Benchmark): a 1024x1024 frame of a UV sphere of about 20k and
// 200k triangles, one point light, ambient + diffuse + specular (n = 32), flat / Gouraud / Phong,
// on 1 and 2 threads; and the PNG encoding of such a frame. Names pair with a reference
// renderer's as `gouraud_200k_t2/shadelab` (see examples/render/README.md for the figures).
//
// When Mesa's OSMesa is found at configure time (optional: libosmesa6-dev), the same mesh is also
// drawn by Mesa's software OpenGL (llvmpipe) in this binary: fixed-function lighting with
// GL_FLAT and GL_SMOOTH shading, and a GLSL per-pixel Phong shader, as `*_t2/llvmpipe`
// (LP_NUM_THREADS=2), so the ratio is measured in one run.
#include <benchmark/benchmark.h>

#include <cstdlib>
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

void bm_png(benchmark::State& state) {
    const core::Scene scene = sphere_scene(142);
    core::RunControl control;
    auto r = core::render(scene, {}, control);
    for (auto _ : state) {
        auto png = api::encode_png(r->image);
        benchmark::DoNotOptimize(png.data());
        state.counters["bytes"] = static_cast<double>(png.size());
    }
}

#ifdef SHADELAB_HAVE_OSMESA

/// An OSMesa context drawing the benchmark scene with OpenGL 2.1 (compatibility profile).
class GlRenderer {
public:
    explicit GlRenderer(const core::Scene& scene) : scene_(scene) {
        const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24,
                               OSMESA_PROFILE, OSMESA_COMPAT_PROFILE, 0};
        context_ = OSMesaCreateContextAttribs(attribs, nullptr);
        if (!context_) return;
        buffer_.resize(static_cast<std::size_t>(scene.width) * scene.height * 4);
        if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, scene.width,
                               scene.height)) {
            OSMesaDestroyContext(context_);
            context_ = nullptr;
            return;
        }
        const core::Mesh& mesh = scene.objects[0].mesh;
        for (const auto& p : mesh.positions)
            positions_.insert(positions_.end(), {static_cast<float>(p.x), static_cast<float>(p.y),
                                                 static_cast<float>(p.z)});
        for (const auto& n : mesh.normals)
            normals_.insert(normals_.end(), {static_cast<float>(n.x), static_cast<float>(n.y),
                                             static_cast<float>(n.z)});
        indices_.assign(mesh.indices.begin(), mesh.indices.end());
        renderer_ = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
        build_program();
    }
    ~GlRenderer() {
        if (context_) OSMesaDestroyContext(context_);
    }
    [[nodiscard]] bool ok() const { return context_ != nullptr; }
    [[nodiscard]] const std::string& name() const { return renderer_; }

    /// One frame: GL_FLAT / GL_SMOOTH fixed-function lighting, or the per-pixel shader.
    void draw(core::Shading shading) {
        const core::Camera& cam = scene_.camera;
        glViewport(0, 0, scene_.width, scene_.height);
        glClearColor(0, 0, 0, 1);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        glEnable(GL_DEPTH_TEST);
        glEnable(GL_CULL_FACE);
        glMatrixMode(GL_PROJECTION);
        glLoadMatrixd(glm::value_ptr(core::clip_from_view(cam, scene_.width, scene_.height)));
        glMatrixMode(GL_MODELVIEW);
        glLoadMatrixd(glm::value_ptr(core::view_from_world(cam)));
        const core::Light& light = scene_.lights[0];
        const core::Material& m = scene_.materials[0];
        const GLfloat pos[] = {static_cast<float>(light.position.x),
                               static_cast<float>(light.position.y),
                               static_cast<float>(light.position.z), 1.0f};
        const GLfloat one[] = {1, 1, 1, 1};
        const GLfloat ambient[] = {static_cast<float>(scene_.ambient.x),
                                   static_cast<float>(scene_.ambient.y),
                                   static_cast<float>(scene_.ambient.z), 1};
        const GLfloat kd[] = {static_cast<float>(m.kd.x), static_cast<float>(m.kd.y),
                              static_cast<float>(m.kd.z), 1};
        const GLfloat ks[] = {static_cast<float>(m.ks), static_cast<float>(m.ks),
                              static_cast<float>(m.ks), 1};
        glLightfv(GL_LIGHT0, GL_POSITION, pos);
        glLightfv(GL_LIGHT0, GL_DIFFUSE, one);
        glLightfv(GL_LIGHT0, GL_SPECULAR, one);
        glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
        glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_TRUE);
        glMaterialfv(GL_FRONT_AND_BACK, GL_AMBIENT, one);
        glMaterialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, kd);
        glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, ks);
        glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, static_cast<float>(m.shininess));
        glEnable(GL_LIGHT0);
        if (shading == core::Shading::kPhong) {
            glDisable(GL_LIGHTING);
            glUseProgram(program_);
        } else {
            glUseProgram(0);
            glEnable(GL_LIGHTING);
            glShadeModel(shading == core::Shading::kFlat ? GL_FLAT : GL_SMOOTH);
        }
        glEnableClientState(GL_VERTEX_ARRAY);
        glEnableClientState(GL_NORMAL_ARRAY);
        glVertexPointer(3, GL_FLOAT, 0, positions_.data());
        glNormalPointer(GL_FLOAT, 0, normals_.data());
        glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(indices_.size()), GL_UNSIGNED_INT,
                       indices_.data());
        glFinish();
    }

private:
    void build_program() {
        // Per-pixel lighting with the fixed-function light and material (GLSL 1.20).
        const char* vs = R"(#version 120
varying vec3 p_eye; varying vec3 n_eye;
void main() { p_eye = vec3(gl_ModelViewMatrix * gl_Vertex); n_eye = gl_NormalMatrix * gl_Normal;
              gl_Position = ftransform(); })";
        const char* fs = R"(#version 120
varying vec3 p_eye; varying vec3 n_eye;
void main() {
  vec3 n = normalize(n_eye); vec3 l = normalize(gl_LightSource[0].position.xyz - p_eye);
  vec3 v = normalize(-p_eye); float nl = dot(n, l);
  vec3 c = gl_LightModel.ambient.rgb * gl_FrontMaterial.ambient.rgb;
  if (nl > 0.0) { vec3 r = 2.0 * nl * n - l;
    c += gl_FrontMaterial.diffuse.rgb * nl +
         gl_FrontMaterial.specular.rgb * pow(max(dot(r, v), 0.0), gl_FrontMaterial.shininess); }
  gl_FragColor = vec4(c, 1.0); })";
        auto compile = [](GLenum type, const char* src) {
            const GLuint sh = glCreateShader(type);
            glShaderSource(sh, 1, &src, nullptr);
            glCompileShader(sh);
            return sh;
        };
        program_ = glCreateProgram();
        glAttachShader(program_, compile(GL_VERTEX_SHADER, vs));
        glAttachShader(program_, compile(GL_FRAGMENT_SHADER, fs));
        glLinkProgram(program_);
    }

    const core::Scene& scene_;
    OSMesaContext context_ = nullptr;
    std::vector<unsigned char> buffer_;
    std::vector<float> positions_, normals_;
    std::vector<unsigned> indices_;
    std::string renderer_;
    GLuint program_ = 0;
};

void bm_llvmpipe(benchmark::State& state, int segments, core::Shading shading) {
    const core::Scene scene = sphere_scene(segments);
    GlRenderer gl(scene);
    if (!gl.ok()) {
        state.SkipWithError("no OSMesa context");
        return;
    }
    for (auto _ : state) gl.draw(shading);
    state.SetLabel(gl.name());
    state.counters["triangles"] = static_cast<double>(scene.objects[0].mesh.face_count());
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
    benchmark::RegisterBenchmark("png_encode_render_1024/shadelab", bm_png)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    return 0;
}

const int kRegistered = register_all();

}  // namespace

