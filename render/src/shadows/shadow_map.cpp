// shadow_map: cube shadow maps (Williams 1978) for point lights, one R32F cube of
// distances re-rendered per light per frame (CLAIMS.md SH, C4, C6). Map size, constant
// and slope-scaled bias are ShadowSettings; with PCF the map is tested with 4 taps in a
// screen pass and the result handed over as a stencil mark.
#include <memory>
#include <string>

#include <glm/gtc/type_ptr.hpp>

#include "../shaders.h"
#include "cube_map.h"
#include "cube_test_shader.h"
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
    map_.setup(setup, settings_.shadow_map_size, settings_.slope_bias);
    if (settings_.pcf) {
      const std::string fragment = std::string("#version 450 core\n#define MODE 0\n") + kCubeTestBody;
      pcf_program_ = build_program(*gl_, shaders::kSceneVertex, fragment.c_str(), "shadow map pcf");
      u_light_ = gl_->GetUniformLocation(pcf_program_, "u_light_position");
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
    if (!settings_.pcf) return {ShadowMarkKind::kCubeDistance, map_.texture(), settings_.bias};
    const gl::Functions& gl = *gl_;
    gl.StencilMask(0xff);
    gl.Clear(GL_STENCIL_BUFFER_BIT);
    gl.UseProgram(pcf_program_);
    gl.Uniform3fv(u_light_, 1, glm::value_ptr(light));
    gl.ActiveTexture(GL_TEXTURE0 + kShadowTextureUnit);
    gl.BindTexture(GL_TEXTURE_CUBE_MAP, map_.texture());
    gl.ActiveTexture(GL_TEXTURE0);
    gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_EQUAL);
    gl.Enable(GL_STENCIL_TEST);
    gl.StencilFunc(GL_ALWAYS, 1, 0xff);
    gl.StencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    draw_scene(gl, setup_.geometry);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    counters_.draw_calls += 2;
    return {ShadowMarkKind::kStencil, 0, 0};
  }

  ShadowCounters counters() const override { return counters_; }

 private:
  ShadowSettings settings_;
  ShadowSetup setup_;
  const gl::Functions* gl_ = nullptr;
  CubeDistanceMap map_;
  GLuint pcf_program_ = 0;
  GLint u_light_ = -1;
  ShadowCounters counters_;
};

}  // namespace

std::unique_ptr<ShadowTechnique> make_shadow_map(const ShadowSettings& settings) {
  return std::make_unique<ShadowMap>(settings);
}

}  // namespace frameplan::render::shadows
