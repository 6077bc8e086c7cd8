#include "frameplan/render/shadows/accuracy.h"

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>

#include "../gl_functions.h"
#include "../shaders.h"
#include "frameplan/render/renderer.h"
#include "frameplan/render/run.h"
#include "frameplan/render/shadows/factory.h"
#include "frameplan/render/shadows/reference_raycast.h"
#include "gl_util.h"

namespace frameplan::render {
namespace {

// The lit pass's cube test (shaders.h kLitFragmentBody, SHADOW_CUBE): kept where shadowed.
constexpr const char* kCubeTestFragment = R"glsl(
#version 450 core
in vec3 v_world;
in vec3 v_normal;
flat in vec3 v_albedo;
uniform vec3 u_light_position;
uniform float u_shadow_bias;
layout(binding = 1) uniform samplerCube u_shadow_cube;
out vec4 o_color;
void main() {
  vec3 to_light = u_light_position - v_world;
  float d = length(to_light);
  vec3 l = to_light / max(d, 1e-4);
  float stored = texture(u_shadow_cube, -l).r;
  if (!(d > stored + u_shadow_bias)) discard;
  o_color = vec4(1.0);
}
)glsl";

// Wraps the technique under test and reads back, per light, which pixels it shadows.
class Probe final : public ShadowTechnique {
 public:
  explicit Probe(ShadowTechnique* inner) : inner_(inner) {}
  ~Probe() override {
    if (gl_ != nullptr && cube_test_ != 0) gl_->DeleteProgram(cube_test_);
  }
  std::string_view variant_id() const override {
    return inner_ != nullptr ? inner_->variant_id() : "none";
  }
  void setup(const ShadowSetup& setup) override {
    setup_ = setup;
    gl_ = setup.gl;
    const std::size_t pixels = static_cast<std::size_t>(setup.width) * setup.height;
    depth_.assign(pixels, 1.0f);
    shadowed_.assign(static_cast<std::size_t>(setup.light_count), std::vector<std::uint8_t>(pixels, 0));
    cube_test_ = shadows::build_program(*gl_, shaders::kSceneVertex, kCubeTestFragment, "cube test");
    u_light_ = gl_->GetUniformLocation(cube_test_, "u_light_position");
    u_bias_ = gl_->GetUniformLocation(cube_test_, "u_shadow_bias");
    if (inner_ != nullptr) inner_->setup(setup);
  }
  void prepare_frame(const ShadowFrame& frame) override {
    depth_read_ = false;
    if (inner_ != nullptr) inner_->prepare_frame(frame);
  }
  ShadowMark mark_shadow(int light_index, const ShadowFrame& frame) override {
    const gl::Functions& gl = *gl_;
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    if (!depth_read_) {
      gl.ReadPixels(0, 0, setup_.width, setup_.height, GL_DEPTH_COMPONENT, GL_FLOAT, depth_.data());
      depth_read_ = true;
      camera_ = *frame.camera;
    }
    ShadowMark mark;
    if (inner_ != nullptr) mark = inner_->mark_shadow(light_index, frame);
    std::vector<std::uint8_t>& out = shadowed_[static_cast<std::size_t>(light_index)];
    if (mark.kind == ShadowMarkKind::kNone) {
      std::fill(out.begin(), out.end(), 0);
      return mark;
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, setup_.target_framebuffer);
    gl.Viewport(0, 0, setup_.width, setup_.height);
    if (mark.kind == ShadowMarkKind::kCubeDistance) {
      gl.StencilMask(0xff);
      gl.Clear(GL_STENCIL_BUFFER_BIT);
      gl.UseProgram(cube_test_);
      gl.Uniform3fv(u_light_, 1,
                    glm::value_ptr(frame.lights[static_cast<std::size_t>(light_index)].position));
      gl.Uniform1f(u_bias_, mark.bias);
      gl.ActiveTexture(GL_TEXTURE0 + kShadowTextureUnit);
      gl.BindTexture(GL_TEXTURE_CUBE_MAP, mark.texture);
      gl.ActiveTexture(GL_TEXTURE0);
      gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
      gl.Enable(GL_DEPTH_TEST);
      gl.DepthFunc(GL_EQUAL);
      gl.DepthMask(GL_FALSE);
      gl.Disable(GL_BLEND);
      gl.Enable(GL_STENCIL_TEST);
      gl.StencilFunc(GL_ALWAYS, 1, 0xff);
      gl.StencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
      shadows::draw_scene(gl, setup_.geometry);
      gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    }
    gl.ReadPixels(0, 0, setup_.width, setup_.height, GL_STENCIL_INDEX, GL_UNSIGNED_BYTE, out.data());
    for (std::uint8_t& s : out) s = s != 0 ? 1 : 0;
    return mark;
  }
  ShadowCounters counters() const override {
    return inner_ != nullptr ? inner_->counters() : ShadowCounters{};
  }

  const std::vector<float>& depth() const { return depth_; }
  const std::vector<std::uint8_t>& shadowed(int light) const {
    return shadowed_[static_cast<std::size_t>(light)];
  }
  const CameraState& camera() const { return camera_; }

 private:
  ShadowTechnique* inner_;
  const gl::Functions* gl_ = nullptr;
  ShadowSetup setup_;
  GLuint cube_test_ = 0;
  GLint u_light_ = -1, u_bias_ = -1;
  bool depth_read_ = false;
  CameraState camera_;
  std::vector<float> depth_;
  std::vector<std::vector<std::uint8_t>> shadowed_;
};

}  // namespace

std::string AccuracyOptions::validate() const {
  if (frame < 0) return "frame must be 0 or more";
  if (timed_frames < 0) return "timed_frames must be 0 or more";
  if (!(ray_offset >= 0.0f)) return "ray_offset must be 0 or more";
  return settings.validate();
}

ShadowAccuracy measure_shadow_accuracy(const scene::SceneSpec& spec, std::string_view variant,
                                       const AccuracyOptions& options) {
  const std::string why = options.validate();
  if (why != "ok") throw std::invalid_argument("accuracy options: " + why);
  const Mesh mesh = load_mesh(spec.mesh);
  std::unique_ptr<Platform> platform = create_platform(options.platform);
  ShadowAccuracy result;
  result.variant = std::string(variant);
  {
    std::unique_ptr<ShadowTechnique> technique = make_shadow_technique(variant, options.settings);
    Probe probe(technique.get());
    RendererOptions checked;
    checked.check_errors = options.check_errors;
    Renderer renderer(*platform, spec, mesh, checked);
    renderer.set_shadow_technique(&probe);
    std::vector<PointLight> lights(static_cast<std::size_t>(renderer.script().light_count()));
    renderer.script().lights(options.frame, lights);
    renderer.render_frame(options.frame);

    // The casters only: the room is a convex box around the lights (dynamic lights are
    // clamped into it), so its walls never stand between a point in it and a light, and
    // leaving them out keeps a wall pixel's reconstruction error (a point a hair behind
    // the wall) from shadowing it at grazing light.
    const ReferenceRaycaster reference(renderer.mesh(), renderer.script().objects());
    const CameraState& camera = probe.camera();
    const glm::dmat4 inverse =
        glm::inverse(glm::dmat4(camera.projection) * glm::dmat4(camera.view));
    const int w = renderer.width(), h = renderer.height();
    std::vector<glm::vec3> world(static_cast<std::size_t>(w) * h);
    std::vector<std::uint8_t> valid(world.size(), 0);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        const double z = probe.depth()[i];
        if (z >= 1.0) continue;  // nothing drawn
        const glm::dvec4 ndc((x + 0.5) / w * 2.0 - 1.0, (y + 0.5) / h * 2.0 - 1.0, z * 2.0 - 1.0,
                             1.0);
        const glm::dvec4 p = inverse * ndc;
        world[i] = glm::vec3(p / p.w);
        valid[i] = 1;
      }
    }
    std::int64_t all_pixels = 0, all_mismatched = 0;
    for (std::size_t l = 0; l < lights.size(); ++l) {
      LightAccuracy a;
      const std::vector<std::uint8_t>& marked = probe.shadowed(static_cast<int>(l));
      if (options.keep_images) {
        a.classes.width = w;
        a.classes.height = h;
        a.classes.rgba.assign(world.size() * 4, 255);
      }
      for (std::size_t i = 0; i < world.size(); ++i) {
        if (!valid[i]) continue;
        ++a.pixels;
        const bool truth = reference.occluded(world[i], lights[l].position, options.ray_offset);
        const bool got = marked[i] != 0;
        if (truth) ++a.reference_shadowed;
        if (options.keep_images) {
          const std::size_t x = i % static_cast<std::size_t>(w), y = i / static_cast<std::size_t>(w);
          std::uint8_t* px = &a.classes.rgba[((static_cast<std::size_t>(h) - 1 - y) * w + x) * 4];
          const std::uint8_t rgb[4][3] = {{170, 170, 170}, {40, 40, 40}, {230, 30, 30}, {30, 60, 230}};
          const int k = truth == got ? (truth ? 1 : 0) : (got ? 3 : 2);
          for (int c = 0; c < 3; ++c) px[c] = rgb[k][c];
        }
        if (truth != got) {
          ++a.mismatched;
          if (got) {
            ++a.false_shadowed;
          } else {
            ++a.false_lit;
          }
        }
      }
      all_pixels += a.pixels;
      all_mismatched += a.mismatched;
      result.max_light_share = std::max(result.max_light_share, a.mismatch_share());
      result.lights.push_back(a);
    }
    result.mismatch_share =
        all_pixels > 0 ? static_cast<double>(all_mismatched) / static_cast<double>(all_pixels) : 0.0;
    platform->make_current();
  }
  if (options.timed_frames > 0) {
    std::unique_ptr<ShadowTechnique> technique = make_shadow_technique(variant, options.settings);
    RendererOptions ro;
    ro.time_passes = false;
    Renderer renderer(*platform, spec, mesh, ro);
    renderer.set_shadow_technique(technique.get());
    FrameStats stats;
    renderer.render_frame(options.frame, stats);  // warm-up
    std::vector<double> times;
    for (int i = 0; i < options.timed_frames; ++i) {
      renderer.render_frame(options.frame + 1 + i, stats);
      times.push_back(stats.frame_ms);
    }
    result.frame_ms = median_and_mad(times).median;
    result.fps = result.frame_ms > 0 ? 1000.0 / result.frame_ms : 0.0;
    platform->make_current();
  }
  return result;
}

}  // namespace frameplan::render
