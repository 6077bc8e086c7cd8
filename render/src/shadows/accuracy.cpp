#include "frameplan/render/shadows/accuracy.h"

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>

#include "../distance_lookup.h"
#include "../gl_functions.h"
#include "../shaders.h"
#include "frameplan/render/renderer.h"
#include "frameplan/render/run.h"
#include "frameplan/render/shadows/factory.h"
#include "frameplan/render/shadows/reference_raycast.h"
#include "gl_util.h"

namespace frameplan::render {
namespace {

// The lit pass's distance-map test (shaders.h kLitFragmentBody, SHADOW_DISTANCE): kept
// where shadowed.
constexpr const char* kDistanceTestFragment = "#version 450 core\n" FRAMEPLAN_GLSL_SHADOW_LOOKUP R"glsl(
in vec3 v_world;
in vec3 v_normal;
flat in vec3 v_albedo;
uniform vec3 u_light_position;
uniform float u_shadow_bias;
out vec4 o_color;
void main() {
  if (!shadow_map_shadows(u_light_position, v_world, u_shadow_bias)) discard;
  o_color = vec4(1.0);
}
)glsl";

// Each pixel's world position and shading normal as the lit pass interpolates them (the
// normal turned to the viewer on back faces, as the lit pass turns it), and its
// triangle's geometric normal turned to the viewer; alpha 1 where something is drawn.
constexpr const char* kSurfaceFragment = R"glsl(
#version 450 core
in vec3 v_world;
in vec3 v_normal;
flat in vec3 v_albedo;
layout(location = 0) out vec4 o_world;
layout(location = 1) out vec4 o_normal;
layout(location = 2) out vec4 o_geometric;
uniform vec3 u_eye;
void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 g = normalize(cross(dFdx(v_world), dFdy(v_world)));
  if (dot(g, u_eye - v_world) < 0.0) g = -g;
  o_world = vec4(v_world, 1.0);
  o_normal = vec4(n, 1.0);
  o_geometric = vec4(g, 1.0);
}
)glsl";

// Wraps the technique under test and reads back, per light, which pixels it shadows.
class Probe final : public ShadowTechnique {
 public:
  explicit Probe(ShadowTechnique* inner) : inner_(inner) {}
  ~Probe() override {
    if (gl_ == nullptr) return;
    if (distance_test_ != 0) gl_->DeleteProgram(distance_test_);
    if (surface_program_ != 0) gl_->DeleteProgram(surface_program_);
    if (surface_fbo_ != 0) gl_->DeleteFramebuffers(1, &surface_fbo_);
    if (surface_depth_ != 0) gl_->DeleteRenderbuffers(1, &surface_depth_);
    if (surface_textures_[0] != 0) gl_->DeleteTextures(3, surface_textures_);
  }
  std::string_view variant_id() const override {
    return inner_ != nullptr ? inner_->variant_id() : "none";
  }
  void setup(const ShadowSetup& setup) override {
    setup_ = setup;
    gl_ = setup.gl;
    const gl::Functions& gl = *gl_;
    const std::size_t pixels = static_cast<std::size_t>(setup.width) * setup.height;
    world_.assign(pixels * 4, 0.0f);
    normal_.assign(pixels * 4, 0.0f);
    geometric_.assign(pixels * 4, 0.0f);
    shadowed_.assign(static_cast<std::size_t>(setup.light_count), std::vector<std::uint8_t>(pixels, 0));
    distance_test_ =
        shadows::build_program(gl, shaders::kSceneVertex, kDistanceTestFragment, "distance test");
    u_light_ = gl.GetUniformLocation(distance_test_, "u_light_position");
    u_bias_ = gl.GetUniformLocation(distance_test_, "u_shadow_bias");
    lookup_.locate(gl, distance_test_);
    surface_program_ =
        shadows::build_program(gl, shaders::kSceneVertex, kSurfaceFragment, "accuracy surfaces");
    u_eye_ = gl.GetUniformLocation(surface_program_, "u_eye");
    gl.GenTextures(3, surface_textures_);
    for (GLuint t : surface_textures_) {
      gl.BindTexture(GL_TEXTURE_2D, t);
      gl.TexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32F, setup.width, setup.height);
    }
    gl.BindTexture(GL_TEXTURE_2D, 0);
    gl.GenRenderbuffers(1, &surface_depth_);
    gl.BindRenderbuffer(GL_RENDERBUFFER, surface_depth_);
    gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, setup.width, setup.height);
    gl.GenFramebuffers(1, &surface_fbo_);
    gl.BindFramebuffer(GL_FRAMEBUFFER, surface_fbo_);
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, surface_textures_[0], 0);
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, surface_textures_[1], 0);
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT2, GL_TEXTURE_2D, surface_textures_[2], 0);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, surface_depth_);
    const GLenum buffers[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    gl.DrawBuffers(3, buffers);
    const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
    gl.BindFramebuffer(GL_FRAMEBUFFER, setup.target_framebuffer);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error("accuracy: the surface framebuffer is incomplete");
    }
    if (inner_ != nullptr) inner_->setup(setup);
  }
  void prepare_frame(const ShadowFrame& frame) override {
    capture_surfaces(frame.camera->position);
    if (inner_ != nullptr) inner_->prepare_frame(frame);
  }
  ShadowMark mark_shadow(int light_index, const ShadowFrame& frame) override {
    const gl::Functions& gl = *gl_;
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    ShadowMark mark;
    if (inner_ != nullptr) mark = inner_->mark_shadow(light_index, frame);
    std::vector<std::uint8_t>& out = shadowed_[static_cast<std::size_t>(light_index)];
    if (mark.kind == ShadowMarkKind::kNone) {
      std::fill(out.begin(), out.end(), 0);
      return mark;
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, setup_.target_framebuffer);
    gl.Viewport(0, 0, setup_.width, setup_.height);
    if (mark.kind == ShadowMarkKind::kDistanceMap) {
      gl.StencilMask(0xff);
      gl.Clear(GL_STENCIL_BUFFER_BIT);
      gl.UseProgram(distance_test_);
      gl.Uniform3fv(u_light_, 1,
                    glm::value_ptr(frame.lights[static_cast<std::size_t>(light_index)].position));
      gl.Uniform1f(u_bias_, mark.bias);
      lookup_.set(gl, *mark.views);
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

  // RGBA per pixel, bottom row first; alpha 1 where something is drawn.
  const std::vector<float>& world() const { return world_; }
  const std::vector<float>& normal() const { return normal_; }
  const std::vector<float>& geometric() const { return geometric_; }
  const std::vector<std::uint8_t>& shadowed(int light) const {
    return shadowed_[static_cast<std::size_t>(light)];
  }

 private:
  // The scene drawn again, as the renderer's passes draw it, into the float targets; then
  // the state the renderer left restored (its FBO, viewport, no depth writes).
  void capture_surfaces(glm::vec3 eye) {
    const gl::Functions& gl = *gl_;
    gl.BindFramebuffer(GL_FRAMEBUFFER, surface_fbo_);
    gl.Viewport(0, 0, setup_.width, setup_.height);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl.DepthMask(GL_TRUE);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    gl.Disable(GL_BLEND);
    gl.Disable(GL_STENCIL_TEST);
    gl.CullFace(GL_BACK);
    const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    gl.ClearBufferfv(GL_COLOR, 0, zero);
    gl.ClearBufferfv(GL_COLOR, 1, zero);
    gl.Clear(GL_DEPTH_BUFFER_BIT);
    gl.UseProgram(surface_program_);
    gl.Uniform3fv(u_eye_, 1, glm::value_ptr(eye));
    shadows::draw_scene(gl, setup_.geometry);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl.ReadPixels(0, 0, setup_.width, setup_.height, GL_RGBA, GL_FLOAT, world_.data());
    gl.ReadBuffer(GL_COLOR_ATTACHMENT1);
    gl.ReadPixels(0, 0, setup_.width, setup_.height, GL_RGBA, GL_FLOAT, normal_.data());
    gl.ReadBuffer(GL_COLOR_ATTACHMENT2);
    gl.ReadPixels(0, 0, setup_.width, setup_.height, GL_RGBA, GL_FLOAT, geometric_.data());
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl.DepthMask(GL_FALSE);
    gl.Enable(GL_CULL_FACE);
    gl.BindFramebuffer(GL_FRAMEBUFFER, setup_.target_framebuffer);
    gl.Viewport(0, 0, setup_.width, setup_.height);
  }

  ShadowTechnique* inner_;
  const gl::Functions* gl_ = nullptr;
  ShadowSetup setup_;
  GLuint distance_test_ = 0;
  DistanceLookupUniforms lookup_;
  GLint u_light_ = -1, u_bias_ = -1;
  GLuint surface_program_ = 0, surface_fbo_ = 0, surface_depth_ = 0;
  GLuint surface_textures_[3] = {0, 0, 0};
  GLint u_eye_ = -1;
  std::vector<float> world_, normal_, geometric_;
  std::vector<std::vector<std::uint8_t>> shadowed_;
};

}  // namespace

namespace {
double share_or_one(std::int64_t part, std::int64_t whole) {
  return whole > 0 ? static_cast<double>(part) / static_cast<double>(whole) : 1.0;
}
}  // namespace

double ShadowConfusion::recall() const { return share_or_one(true_shadowed, reference_shadowed()); }
double ShadowConfusion::precision() const { return share_or_one(true_shadowed, drawn_shadowed()); }
double ShadowConfusion::iou() const {
  return share_or_one(true_shadowed, true_shadowed + false_shadowed + false_lit);
}
ShadowConfusion& ShadowConfusion::operator+=(const ShadowConfusion& o) {
  true_shadowed += o.true_shadowed;
  false_shadowed += o.false_shadowed;
  false_lit += o.false_lit;
  true_lit += o.true_lit;
  return *this;
}

double ShadowAccuracy::min_light_iou(std::int64_t min_shadow_pixels) const {
  double worst = 1.0;
  for (const LightAccuracy& l : lights) {
    if (l.shadow.reference_shadowed() >= min_shadow_pixels) worst = std::min(worst, l.shadow.iou());
  }
  return worst;
}

double ShadowAccuracy::min_light_recall(std::int64_t min_shadow_pixels) const {
  double worst = 1.0;
  for (const LightAccuracy& l : lights) {
    if (l.shadow.reference_shadowed() >= min_shadow_pixels) {
      worst = std::min(worst, l.shadow.recall());
    }
  }
  return worst;
}

Image shadow_diff_image(const ShadowAccuracy& accuracy, std::size_t light) {
  if (light >= accuracy.lights.size()) {
    throw std::invalid_argument("shadow_diff_image: light " + std::to_string(light) + " of " +
                                std::to_string(accuracy.lights.size()));
  }
  const std::vector<PixelClass>& classes = accuracy.lights[light].classes;
  const Image& frame = accuracy.frame;
  if (classes.empty() || classes.size() * 4 != frame.rgba.size()) {
    throw std::invalid_argument("shadow_diff_image: measured without keep_images");
  }
  Image out = frame;
  for (std::size_t i = 0; i < classes.size(); ++i) {
    std::uint8_t* px = &out.rgba[i * 4];
    if (classes[i] == PixelClass::kFalseLit) {
      px[0] = 255, px[1] = 40, px[2] = 40;
    } else if (classes[i] == PixelClass::kFalseShadowed) {
      px[0] = 0, px[1] = 230, px[2] = 255;
    } else {
      // Grey: the frame dimmed over a level per class, so the shadow shows where the
      // light is too far or too faint to show it in the frame itself: lit by both light,
      // shadowed by both darker, the pixels not counted darkest.
      const double luma = 0.299 * px[0] + 0.587 * px[1] + 0.114 * px[2];
      const double grey = classes[i] == PixelClass::kBothLit        ? 110.0 + 0.4 * luma
                          : classes[i] == PixelClass::kBothShadowed ? 55.0 + 0.4 * luma
                                                                    : 20.0 + 0.25 * luma;
      for (int c = 0; c < 3; ++c) px[c] = static_cast<std::uint8_t>(grey);
    }
    px[3] = 255;
  }
  return out;
}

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
  // The spec's map size sizes a variant that has a map; the others are measured as they are.
  const ShadowSettings settings =
      has_map_size(variant) ? shadow_settings_for(variant, spec, options.settings) : options.settings;
  {
    std::unique_ptr<ShadowTechnique> technique = make_shadow_technique(variant, settings);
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
    const int w = renderer.width(), h = renderer.height();
    const std::size_t pixel_count = static_cast<std::size_t>(w) * h;
    const std::vector<float>& world = probe.world();
    const std::vector<float>& normal = probe.normal();
    const std::vector<float>& geometric = probe.geometric();
    std::int64_t all_pixels = 0, all_mismatched = 0;
    for (std::size_t l = 0; l < lights.size(); ++l) {
      LightAccuracy a;
      const PointLight& light = lights[l];
      const std::vector<std::uint8_t>& marked = probe.shadowed(static_cast<int>(l));
      if (options.keep_images) a.classes.assign(pixel_count, PixelClass::kNotDrawn);
      for (std::size_t i = 0; i < pixel_count; ++i) {
        if (world[i * 4 + 3] < 0.5f) continue;  // nothing drawn
        ++a.pixels;
        const glm::vec3 p(world[i * 4], world[i * 4 + 1], world[i * 4 + 2]);
        const glm::vec3 n(normal[i * 4], normal[i * 4 + 1], normal[i * 4 + 2]);
        const glm::vec3 to_light = light.position - p;
        const float d = glm::length(to_light);
        const double ndl = d > 0.0f ? glm::dot(n, to_light) / d : 0.0;
        const double q = d / light.range;
        const glm::vec3 g(geometric[i * 4], geometric[i * 4 + 1], geometric[i * 4 + 2]);
        const bool geo_facing = glm::dot(g, to_light) > 0.0f;
        const bool counted =
            geo_facing && ndl > 0.0 && ndl / (1.0 + q * q) >= kVisibleContribution;
        const bool truth = reference.occluded(p, light.position, options.ray_offset);
        const bool got = marked[i] != 0;
        if (truth) ++a.reference_shadowed;
        if (counted) {
          if (truth) {
            ++(got ? a.shadow.true_shadowed : a.shadow.false_lit);
          } else {
            ++(got ? a.shadow.false_shadowed : a.shadow.true_lit);
          }
        }
        if (options.keep_images) {
          const std::size_t x = i % static_cast<std::size_t>(w), y = i / static_cast<std::size_t>(w);
          a.classes[(static_cast<std::size_t>(h) - 1 - y) * w + x] =
              !geo_facing     ? PixelClass::kFacingAway
              : !counted      ? PixelClass::kNotCounted
              : truth == got  ? (truth ? PixelClass::kBothShadowed : PixelClass::kBothLit)
              : got           ? PixelClass::kFalseShadowed
                              : PixelClass::kFalseLit;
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
      result.shadow += a.shadow;
      result.lights.push_back(a);
    }
    if (options.keep_images) result.frame = renderer.read_image();
    result.mismatch_share =
        all_pixels > 0 ? static_cast<double>(all_mismatched) / static_cast<double>(all_pixels) : 0.0;
    platform->make_current();
  }
  if (options.timed_frames > 0) {
    std::unique_ptr<ShadowTechnique> technique = make_shadow_technique(variant, settings);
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
