// shadow_map: shadow maps (Williams 1978) for point lights, a map of distances re-rendered
// per light per frame (CLAIMS.md SH, C4, C6): fitted to the casters the light shades (one
// view, or the cube faces they reach, each cropped to them; distance_map.h), or the whole
// cube with ShadowSettings::fit_maps off. Map size, constant and slope-scaled bias are
// ShadowSettings; with PCF the map is tested with 4 taps in a screen pass and the result
// handed over as a stencil mark.
//
// Its limit: a shadow's edge is placed to the map texel it falls in, as that texel lands
// on the receiver. Where the light's view of the receiver is oblique (a grazing light, a
// receiver far behind a small caster) one texel spans many screen pixels, and the edge
// is blocky by that much; fitting shrinks texels to the casters' extent, never below it.
#include <memory>
#include <string>

#include <glm/gtc/type_ptr.hpp>

#include "../shaders.h"
#include "../distance_lookup.h"
#include "distance_map.h"
#include "distance_test_shader.h"
#include "techniques.h"

namespace frameplan::render::shadows {
namespace {

class ShadowMap final : public ShadowTechnique {
 public:
  explicit ShadowMap(const ShadowSettings& s) : settings_(s) {}
  ~ShadowMap() override {
    if (gl_ != nullptr && pcf_program_ != 0) gl_->DeleteProgram(pcf_program_);
  }
  std::string_view variant_id() const override { return "shadow_map"; }

  void setup(const ShadowSetup& setup) override {
    setup_ = setup;
    gl_ = setup.gl;
    map_.setup(setup, settings_.shadow_map_size, settings_.slope_bias, settings_.fit_maps);
    if (settings_.pcf) {
      const std::string fragment = std::string("#version 450 core\n#define MODE 0\n") + kDistanceTestBody;
      pcf_program_ = build_program(*gl_, shaders::kSceneVertex, fragment.c_str(), "shadow map pcf");
      u_light_ = gl_->GetUniformLocation(pcf_program_, "u_light_position");
      lookup_.locate(*gl_, pcf_program_);
      gl_->UseProgram(pcf_program_);
      gl_->Uniform1f(gl_->GetUniformLocation(pcf_program_, "u_shadow_bias"), settings_.bias);
      gl_->Uniform1f(gl_->GetUniformLocation(pcf_program_, "u_texels"), 1.0f);
      gl_->Uniform1f(gl_->GetUniformLocation(pcf_program_, "u_map_size"),
                     static_cast<float>(settings_.shadow_map_size));
      gl_->UseProgram(0);
    }
  }

  void prepare_frame(const ShadowFrame&) override { counters_ = {}; }

  ShadowMark mark_shadow(int light_index, const ShadowFrame& frame) override {
    const glm::vec3 light = frame.lights[static_cast<std::size_t>(light_index)].position;
    const int draws = map_.render(light);
    counters_.draw_calls += draws;
    counters_.triangles += draws * (setup_.geometry.mesh != nullptr
                                        ? setup_.geometry.mesh->triangle_count()
                                        : 0) * static_cast<std::int64_t>(setup_.geometry.objects.size());
    if (!settings_.pcf) return {ShadowMarkKind::kDistanceMap, &map_.views(), settings_.bias};
    const gl::Functions& gl = *gl_;
    gl.StencilMask(0xff);
    gl.Clear(GL_STENCIL_BUFFER_BIT);
    gl.UseProgram(pcf_program_);
    gl.Uniform3fv(u_light_, 1, glm::value_ptr(light));
    lookup_.set(gl, map_.views());
    gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_EQUAL);
    gl.Enable(GL_STENCIL_TEST);
    gl.StencilFunc(GL_ALWAYS, 1, 0xff);
    gl.StencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    draw_scene(gl, setup_.geometry);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    counters_.draw_calls += 2;
    return {ShadowMarkKind::kStencil, nullptr, 0};
  }

  ShadowCounters counters() const override { return counters_; }

 private:
  ShadowSettings settings_;
  ShadowSetup setup_;
  const gl::Functions* gl_ = nullptr;
  DistanceMap map_;
  GLuint pcf_program_ = 0;
  GLint u_light_ = -1;
  DistanceLookupUniforms lookup_;
  ShadowCounters counters_;
};

}  // namespace

std::unique_ptr<ShadowTechnique> make_shadow_map(const ShadowSettings& settings) {
  return std::make_unique<ShadowMap>(settings);
}

}  // namespace frameplan::render::shadows
