#include "post_chain.h"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>

#include "../shadows/gl_util.h"
#include "post_shaders.h"

namespace frameplan::render {
namespace {

constexpr int kDisplacementSize = 64;

// A tiling displacement map: two smooth noise fields (R, G) around 0.5.
std::vector<std::uint8_t> make_displacement(int n) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(n) * n * 4);
  constexpr float kTau = 6.2831853f;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const float u = static_cast<float>(i) / static_cast<float>(n);
      const float v = static_cast<float>(j) / static_cast<float>(n);
      const float dx = 0.5f * std::sin(kTau * (2 * u + v)) + 0.3f * std::sin(kTau * (5 * v - 3 * u)) +
                       0.2f * std::cos(kTau * (7 * u + 4 * v));
      const float dy = 0.5f * std::cos(kTau * (u - 2 * v)) + 0.3f * std::sin(kTau * (4 * u + 5 * v)) +
                       0.2f * std::sin(kTau * (6 * v - 7 * u));
      std::uint8_t* p = out.data() + (static_cast<std::size_t>(j) * n + i) * 4;
      p[0] = static_cast<std::uint8_t>(std::lround(127.5f + 127.0f * dx));
      p[1] = static_cast<std::uint8_t>(std::lround(127.5f + 127.0f * dy));
      p[2] = 128;
      p[3] = 255;
    }
  }
  return out;
}

void bind_texture(const gl::Functions& gl, int unit, GLuint texture) {
  gl.ActiveTexture(GL_TEXTURE0 + static_cast<GLenum>(unit));
  gl.BindTexture(GL_TEXTURE_2D, texture);
}

}  // namespace

void PostSettings::validate() const {
  auto check = [](bool ok, const char* field, const char* range) {
    if (!ok) throw std::invalid_argument(std::string("post settings: ") + field + " must be in " + range);
  };
  check(bloom_threshold >= 0 && bloom_threshold <= 1e6f, "bloom_threshold", "[0, 1e6]");
  check(bloom_low >= 0 && bloom_low <= 100, "bloom_low", "[0, 100]");
  check(bloom_high >= 0 && bloom_high <= 100, "bloom_high", "[0, 100]");
  check(displacement_px >= 0 && displacement_px <= 64, "displacement_px", "[0, 64]");
  check(!focus_distance || (*focus_distance > 0 && std::isfinite(*focus_distance)), "focus_distance",
        "(0, inf)");
  check(aperture >= 0 && aperture <= 1000, "aperture", "[0, 1000]");
  check(max_blur_px >= 0 && max_blur_px <= 32, "max_blur_px", "[0, 32]");
  check(halo_intensity >= 0 && halo_intensity <= 100, "halo_intensity", "[0, 100]");
  check(halo_radius_px > 0 && halo_radius_px <= 1000, "halo_radius_px", "(0, 1000]");
}

PostChain::PostChain(const gl::Functions& gl, const GroupingPlan& plan, const PostSettings& post,
                     float exposure, bool float_output, int width, int height, GLuint scene_color,
                     GLuint scene_depth, GLuint empty_vao, SsaoPass* ssao)
    : gl_(gl),
      plan_(plan),
      settings_(post),
      exposure_(exposure),
      float_output_(float_output && plan.hdr()),
      width_(width),
      height_(height),
      scene_color_(scene_color),
      scene_depth_(scene_depth),
      vao_(empty_vao),
      ssao_(ssao) {
  try {
    output_ = make_color_target(gl, float_output_ ? GL_RGBA32F : GL_RGBA8, width, height, "output");
    const std::string header = composite_header(plan, post.motion_blur);
    composite_ = shadows::build_program(gl, shadows::kFullscreenVertex,
                                        (header + shaders::kCompositeFragment).c_str(), "composite");
    if (plan.post >= 0) {
      const int hw = std::max(1, width / 2), hh = std::max(1, height / 2);
      bloom_a_ = make_color_target(gl, GL_RGBA16F, hw, hh, "bloom");
      bloom_b_ = make_color_target(gl, GL_RGBA16F, hw, hh, "bloom");
      bright_ = shadows::build_program(gl, shadows::kFullscreenVertex, shaders::kBrightFragment, "bright");
      blur_ = shadows::build_program(gl, shadows::kFullscreenVertex, shaders::kBlurFragment, "blur");
      u_bright_texel_ = gl.GetUniformLocation(bright_, "u_texel");
      u_threshold_ = gl.GetUniformLocation(bright_, "u_threshold");
      u_blur_texel_ = gl.GetUniformLocation(blur_, "u_texel");
      u_direction_ = gl.GetUniformLocation(blur_, "u_direction");
      const std::vector<std::uint8_t> d = make_displacement(kDisplacementSize);
      gl.GenTextures(1, &displacement_);
      gl.BindTexture(GL_TEXTURE_2D, displacement_);
      gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
      gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, kDisplacementSize, kDisplacementSize, 0, GL_RGBA,
                    GL_UNSIGNED_BYTE, d.data());
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
      gl.BindTexture(GL_TEXTURE_2D, 0);
    }
  } catch (...) {
    destroy_color_target(gl, output_);
    destroy_color_target(gl, bloom_a_);
    destroy_color_target(gl, bloom_b_);
    for (GLuint p : {composite_, bright_, blur_}) {
      if (p) gl.DeleteProgram(p);
    }
    if (displacement_) gl.DeleteTextures(1, &displacement_);
    throw;
  }
  const GLuint c = composite_;
  u_.texel = gl.GetUniformLocation(c, "u_texel");
  u_.size = gl.GetUniformLocation(c, "u_size");
  u_.near_plane = gl.GetUniformLocation(c, "u_near");
  u_.far_plane = gl.GetUniformLocation(c, "u_far");
  u_.bloom = gl.GetUniformLocation(c, "u_bloom_intensity");
  u_.displace = gl.GetUniformLocation(c, "u_displace_px");
  u_.focus = gl.GetUniformLocation(c, "u_focus");
  u_.aperture = gl.GetUniformLocation(c, "u_aperture");
  u_.max_blur = gl.GetUniformLocation(c, "u_max_blur_px");
  u_.view_proj = gl.GetUniformLocation(c, "u_view_proj");
  u_.inv_view_proj = gl.GetUniformLocation(c, "u_inv_view_proj");
  u_.prev_view_proj = gl.GetUniformLocation(c, "u_prev_view_proj");
  u_.halo = gl.GetUniformLocation(c, "u_halo_intensity");
  u_.halo_radius = gl.GetUniformLocation(c, "u_halo_radius_px");
  u_.light_count = gl.GetUniformLocation(c, "u_light_count");
  u_.exposure = gl.GetUniformLocation(c, "u_exposure");
}

PostChain::~PostChain() {
  destroy_color_target(gl_, output_);
  destroy_color_target(gl_, bloom_a_);
  destroy_color_target(gl_, bloom_b_);
  for (GLuint p : {composite_, bright_, blur_}) {
    if (p) gl_.DeleteProgram(p);
  }
  if (displacement_) gl_.DeleteTextures(1, &displacement_);
}

int PostChain::post_targets() const {
  if (plan_.post < 0) return 0;
  return 3 + (plan_.post_ssao() ? 1 : 0);  // output, two bloom targets, [AO]
}

int PostChain::programs() const { return plan_.post >= 0 ? 3 : 1; }

std::int64_t PostChain::bytes() const { return output_.bytes + bloom_a_.bytes + bloom_b_.bytes; }

int PostChain::run(const PostFrame& frame) {
  const gl::Functions& gl = gl_;
  int passes = 0;
  gl.Disable(GL_DEPTH_TEST);
  gl.DepthMask(GL_FALSE);
  gl.Disable(GL_BLEND);
  gl.Disable(GL_STENCIL_TEST);
  gl.Disable(GL_CULL_FACE);
  gl.BindVertexArray(vao_);
  if (plan_.post_ssao() && ssao_ != nullptr) {
    ssao_->run(frame.projection, 2.0f, 1.0f);
    ++passes;
  }
  if (plan_.post >= 0) {
    // Bloom: bright pass at half resolution, then a horizontal and a vertical blur.
    const glm::vec2 texel(1.0f / static_cast<float>(bloom_a_.width),
                          1.0f / static_cast<float>(bloom_a_.height));
    gl.Viewport(0, 0, bloom_a_.width, bloom_a_.height);
    gl.BindFramebuffer(GL_FRAMEBUFFER, bloom_a_.fbo);
    gl.UseProgram(bright_);
    gl.Uniform2fv(u_bright_texel_, 1, glm::value_ptr(texel));
    gl.Uniform1f(u_threshold_, settings_.bloom_threshold);
    bind_texture(gl, 0, scene_color_);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
    gl.UseProgram(blur_);
    gl.Uniform2fv(u_blur_texel_, 1, glm::value_ptr(texel));
    const glm::vec2 horizontal(1.0f, 0.0f), vertical(0.0f, 1.0f);
    gl.BindFramebuffer(GL_FRAMEBUFFER, bloom_b_.fbo);
    gl.Uniform2fv(u_direction_, 1, glm::value_ptr(horizontal));
    bind_texture(gl, 0, bloom_a_.texture);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
    gl.BindFramebuffer(GL_FRAMEBUFFER, bloom_a_.fbo);
    gl.Uniform2fv(u_direction_, 1, glm::value_ptr(vertical));
    bind_texture(gl, 0, bloom_b_.texture);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
    passes += 3;
  }
  gl.BindFramebuffer(GL_FRAMEBUFFER, output_.fbo);
  gl.Viewport(0, 0, width_, height_);
  gl.UseProgram(composite_);
  const glm::vec2 size(static_cast<float>(width_), static_cast<float>(height_));
  const glm::vec2 texel(1.0f / size.x, 1.0f / size.y);
  gl.Uniform2fv(u_.texel, 1, glm::value_ptr(texel));
  gl.Uniform2fv(u_.size, 1, glm::value_ptr(size));
  gl.Uniform1f(u_.near_plane, frame.near_plane);
  gl.Uniform1f(u_.far_plane, frame.far_plane);
  gl.Uniform1f(u_.bloom, plan_.post >= 1 ? settings_.bloom_high : settings_.bloom_low);
  gl.Uniform1f(u_.displace, settings_.displacement_px);
  gl.Uniform1f(u_.focus, settings_.focus_distance.value_or(frame.focus_distance));
  gl.Uniform1f(u_.aperture, settings_.aperture);
  gl.Uniform1f(u_.max_blur, settings_.max_blur_px);
  const glm::mat4 inverse = glm::inverse(frame.view_proj);
  gl.UniformMatrix4fv(u_.view_proj, 1, GL_FALSE, glm::value_ptr(frame.view_proj));
  gl.UniformMatrix4fv(u_.inv_view_proj, 1, GL_FALSE, glm::value_ptr(inverse));
  gl.UniformMatrix4fv(u_.prev_view_proj, 1, GL_FALSE, glm::value_ptr(frame.prev_view_proj));
  gl.Uniform1f(u_.halo, settings_.halo_intensity);
  gl.Uniform1f(u_.halo_radius, settings_.halo_radius_px);
  gl.Uniform1i(u_.light_count, frame.light_count);
  gl.Uniform1f(u_.exposure, exposure_);
  bind_texture(gl, 0, scene_color_);
  bind_texture(gl, 1, scene_depth_);
  bind_texture(gl, 2, bloom_a_.texture);
  bind_texture(gl, 3, ssao_ != nullptr ? ssao_->texture() : 0);
  bind_texture(gl, 4, displacement_);
  gl.ActiveTexture(GL_TEXTURE0);
  gl.DrawArrays(GL_TRIANGLES, 0, 3);
  ++passes;
  return passes;
}

}  // namespace frameplan::render
