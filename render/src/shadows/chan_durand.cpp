// chan_durand: the hybrid of Chan & Durand 2004 (CLAIMS.md SH, C3, C6, T4.2). A shadow
// map is rendered per light (fitted to the casters as shadow_map's is, distance_map.h); a screen pass marks the pixels where its test is
// ambiguous (the test differs between taps around the pixel's direction -- a depth
// discontinuity, the shadow's silhouette -- or the pixel lies within a small distance of
// the stored surface) in stencil bit 0x40, and the pixels it decides are shadowed in bit
// 0x80. The shadow volumes are then rasterised with depth-fail counting in the low six
// bits only where bit 0x40 is set (stencil masking), and a full-screen pass clears 0x40:
// a pixel is lit (stencil 0) when the map decided lit, or it was ambiguous and the
// volumes count it outside.
//
// Its limit: the map only decides where it is sure; every pixel within a tap of a map
// edge or near a stored surface goes to the volumes, so it is as exact as depth_fail and
// its cost is the map's plus the volumes' over the ambiguous band, which is wider (in
// pixels) the coarser the map's texels fall on the receivers.
#include <memory>
#include <string>
#include <vector>

#include <glm/gtc/type_ptr.hpp>

#include "../shaders.h"
#include "../distance_lookup.h"
#include "distance_map.h"
#include "distance_test_shader.h"
#include "shadow_volume.h"
#include "techniques.h"

namespace frameplan::render::shadows {
namespace {

constexpr GLint kAmbiguousBit = 0x40;
constexpr GLint kShadowedBit = 0x80;
constexpr GLuint kCountBits = 0x3f;

class ChanDurand final : public ShadowTechnique {
 public:
  explicit ChanDurand(const ShadowSettings& s) : settings_(s) {}
  ~ChanDurand() override {
    if (gl_ == nullptr) return;
    for (GLuint p : {ambiguous_program_, shadowed_program_, clear_program_}) {
      if (p != 0) gl_->DeleteProgram(p);
    }
    if (empty_vao_ != 0) gl_->DeleteVertexArrays(1, &empty_vao_);
  }
  std::string_view variant_id() const override { return "chan_durand"; }

  void setup(const ShadowSetup& setup) override {
    setup_ = setup;
    gl_ = setup.gl;
    const gl::Functions& gl = *gl_;
    map_.setup(setup, settings_.shadow_map_size, settings_.slope_bias, settings_.fit_maps);
    builder_.setup(setup.geometry);
    vertices_.reserve(builder_.max_vertices());
    rasterizer_.setup(gl, builder_.max_vertices());
    const std::string ambiguous = std::string("#version 450 core\n#define MODE 1\n") + kDistanceTestBody;
    const std::string shadowed = std::string("#version 450 core\n#define MODE 2\n") + kDistanceTestBody;
    ambiguous_program_ = build_program(gl, shaders::kSceneVertex, ambiguous.c_str(), "chan_durand ambiguous");
    shadowed_program_ = build_program(gl, shaders::kSceneVertex, shadowed.c_str(), "chan_durand shadowed");
    clear_program_ = build_program(gl, kFullscreenVertex, kEmptyFragment, "chan_durand clear");
    for (GLuint p : {ambiguous_program_, shadowed_program_}) {
      gl.UseProgram(p);
      gl.Uniform1f(gl.GetUniformLocation(p, "u_shadow_bias"), settings_.bias);
      gl.Uniform1f(gl.GetUniformLocation(p, "u_texels"), settings_.ambiguity_texels);
      gl.Uniform1f(gl.GetUniformLocation(p, "u_map_size"), static_cast<float>(settings_.shadow_map_size));
      gl.Uniform1f(gl.GetUniformLocation(p, "u_ambiguity_distance"), settings_.ambiguity_distance);
    }
    gl.UseProgram(0);
    u_light_ambiguous_ = gl.GetUniformLocation(ambiguous_program_, "u_light_position");
    u_light_shadowed_ = gl.GetUniformLocation(shadowed_program_, "u_light_position");
    lookup_ambiguous_.locate(gl, ambiguous_program_);
    lookup_shadowed_.locate(gl, shadowed_program_);
    gl.GenVertexArrays(1, &empty_vao_);
  }

  void prepare_frame(const ShadowFrame&) override { counters_ = {}; }

  ShadowMark mark_shadow(int light_index, const ShadowFrame& frame) override {
    const gl::Functions& gl = *gl_;
    const glm::vec3 light = frame.lights[static_cast<std::size_t>(light_index)].position;
    gl.StencilMask(0xff);
    gl.Clear(GL_STENCIL_BUFFER_BIT);
    if (builder_.instance_count() == 0) return {ShadowMarkKind::kStencil, nullptr, 0};
    const int map_draws = map_.render(light);
    counters_.draw_calls += map_draws;
    counters_.triangles += map_draws * setup_.geometry.mesh->triangle_count() *
                           static_cast<std::int64_t>(setup_.geometry.objects.size());

    // Classification: which pixels the map cannot decide, and which it shadows.
    gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_EQUAL);
    gl.DepthMask(GL_FALSE);
    gl.Enable(GL_STENCIL_TEST);
    gl.StencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    gl.UseProgram(ambiguous_program_);
    gl.Uniform3fv(u_light_ambiguous_, 1, glm::value_ptr(light));
    lookup_ambiguous_.set(gl, map_.views());
    gl.StencilFunc(GL_ALWAYS, kAmbiguousBit, 0xff);
    draw_scene(gl, setup_.geometry);
    gl.UseProgram(shadowed_program_);
    gl.Uniform3fv(u_light_shadowed_, 1, glm::value_ptr(light));
    lookup_shadowed_.set(gl, map_.views());
    gl.StencilFunc(GL_ALWAYS, kShadowedBit, 0xff);
    draw_scene(gl, setup_.geometry);
    counters_.draw_calls += 4;

    // Volumes, counted only where the map was ambiguous.
    vertices_.clear();
    counters_.silhouette_edges += builder_.build(light, SilhouetteKernel::kScalar, 0.0f, vertices_);
    rasterizer_.upload(vertices_);
    rasterizer_.begin_depth_fail(GL_EQUAL, kAmbiguousBit, kAmbiguousBit, kCountBits);
    rasterizer_.draw(0, vertices_.size());
    rasterizer_.end();
    counters_.draw_calls += 1;
    counters_.triangles += static_cast<std::int64_t>(vertices_.size() / 3);
    counters_.shadow_volume_triangles += static_cast<std::int64_t>(vertices_.size() / 3);

    // Clear the ambiguity bit everywhere, keeping the counts and the decided shadow.
    gl.UseProgram(clear_program_);
    gl.BindVertexArray(empty_vao_);
    gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    gl.Disable(GL_DEPTH_TEST);
    gl.Disable(GL_CULL_FACE);
    gl.Enable(GL_STENCIL_TEST);
    gl.StencilMask(static_cast<GLuint>(kAmbiguousBit));
    gl.StencilFunc(GL_ALWAYS, 0, 0xff);
    gl.StencilOp(GL_REPLACE, GL_REPLACE, GL_REPLACE);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl.Enable(GL_DEPTH_TEST);
    gl.Enable(GL_CULL_FACE);
    gl.StencilMask(0xff);
    gl.BindVertexArray(0);
    counters_.draw_calls += 1;
    return {ShadowMarkKind::kStencil, nullptr, 0};
  }

  ShadowCounters counters() const override { return counters_; }

 private:
  ShadowSettings settings_;
  ShadowSetup setup_;
  const gl::Functions* gl_ = nullptr;
  DistanceMap map_;
  DistanceLookupUniforms lookup_ambiguous_, lookup_shadowed_;
  VolumeBuilder builder_;
  VolumeRasterizer rasterizer_;
  std::vector<glm::vec4> vertices_;
  GLuint ambiguous_program_ = 0, shadowed_program_ = 0, clear_program_ = 0, empty_vao_ = 0;
  GLint u_light_ambiguous_ = -1, u_light_shadowed_ = -1;
  ShadowCounters counters_;
};

}  // namespace

std::unique_ptr<ShadowTechnique> make_chan_durand(const ShadowSettings& settings) {
  return std::make_unique<ChanDurand>(settings);
}

}  // namespace frameplan::render::shadows
