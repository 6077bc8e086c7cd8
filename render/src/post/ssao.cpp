#include "ssao.h"

#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>
#include <stdexcept>
#include <string>

#include "../shadows/gl_util.h"
#include "post_shaders.h"

namespace frameplan::render {

ColorTarget make_color_target(const gl::Functions& gl, GLenum internal_format, int width,
                              int height, const char* name) {
  ColorTarget t;
  t.width = width;
  t.height = height;
  int bytes_per_texel = 4;
  if (internal_format == GL_R8) bytes_per_texel = 1;
  if (internal_format == GL_RGBA16F) bytes_per_texel = 8;
  if (internal_format == GL_RGBA32F) bytes_per_texel = 16;
  t.bytes = static_cast<std::int64_t>(width) * height * bytes_per_texel;
  gl.GenTextures(1, &t.texture);
  gl.BindTexture(GL_TEXTURE_2D, t.texture);
  gl.TexStorage2D(GL_TEXTURE_2D, 1, internal_format, width, height);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  gl.BindTexture(GL_TEXTURE_2D, 0);
  gl.GenFramebuffers(1, &t.fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo);
  gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t.texture, 0);
  const GLenum draw_buffer = GL_COLOR_ATTACHMENT0;
  gl.DrawBuffers(1, &draw_buffer);
  const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    destroy_color_target(gl, t);
    throw std::runtime_error(std::string("renderer: the ") + name + " target (" +
                             std::to_string(width) + "x" + std::to_string(height) +
                             ") is incomplete");
  }
  return t;
}

void destroy_color_target(const gl::Functions& gl, ColorTarget& t) {
  if (t.fbo) gl.DeleteFramebuffers(1, &t.fbo);
  if (t.texture) gl.DeleteTextures(1, &t.texture);
  t.fbo = t.texture = 0;
}

SsaoPass::SsaoPass(const gl::Functions& gl, int width, int height, GLuint depth_texture,
                   GLuint empty_vao)
    : gl_(gl), width_(width), height_(height), depth_(depth_texture), vao_(empty_vao) {
  const ColorTarget t = make_color_target(gl, GL_R8, width, height, "ambient occlusion");
  texture_ = t.texture;
  fbo_ = t.fbo;
  try {
    program_ = shadows::build_program(gl, shadows::kFullscreenVertex, shaders::kSsaoFragment, "ssao");
  } catch (...) {
    gl.DeleteFramebuffers(1, &fbo_);
    gl.DeleteTextures(1, &texture_);
    throw;
  }
  u_projection_ = gl.GetUniformLocation(program_, "u_projection");
  u_inv_projection_ = gl.GetUniformLocation(program_, "u_inv_projection");
  u_texel_ = gl.GetUniformLocation(program_, "u_texel");
  u_radius_ = gl.GetUniformLocation(program_, "u_radius");
  u_strength_ = gl.GetUniformLocation(program_, "u_strength");
}

SsaoPass::~SsaoPass() {
  if (program_) gl_.DeleteProgram(program_);
  if (fbo_) gl_.DeleteFramebuffers(1, &fbo_);
  if (texture_) gl_.DeleteTextures(1, &texture_);
}

void SsaoPass::run(const glm::mat4& projection, float radius, float strength) {
  const gl::Functions& gl = gl_;
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl.Viewport(0, 0, width_, height_);
  gl.Disable(GL_DEPTH_TEST);
  gl.Disable(GL_BLEND);
  gl.Disable(GL_STENCIL_TEST);
  gl.Disable(GL_CULL_FACE);
  gl.UseProgram(program_);
  const glm::mat4 inverse = glm::inverse(projection);
  gl.UniformMatrix4fv(u_projection_, 1, GL_FALSE, glm::value_ptr(projection));
  gl.UniformMatrix4fv(u_inv_projection_, 1, GL_FALSE, glm::value_ptr(inverse));
  const glm::vec2 texel(1.0f / static_cast<float>(width_), 1.0f / static_cast<float>(height_));
  gl.Uniform2fv(u_texel_, 1, glm::value_ptr(texel));
  gl.Uniform1f(u_radius_, radius);
  gl.Uniform1f(u_strength_, strength);
  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindTexture(GL_TEXTURE_2D, depth_);
  gl.BindVertexArray(vao_);
  gl.DrawArrays(GL_TRIANGLES, 0, 3);
}

}  // namespace frameplan::render
