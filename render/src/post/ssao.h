// Screen-space ambient occlusion (post_shaders.h kSsaoFragment), private to render/src/:
// shading high (darkens the base pass) and post medium/high (darkens the image) share
// one. An R8 visibility texture of the target's size, its FBO and program, made at setup.
#pragma once

#include <glm/mat4x4.hpp>

#include "../gl_functions.h"

namespace frameplan::render {

class SsaoPass {
 public:
  SsaoPass(const gl::Functions& gl, int width, int height, GLuint depth_texture, GLuint empty_vao);
  ~SsaoPass();
  SsaoPass(const SsaoPass&) = delete;
  SsaoPass& operator=(const SsaoPass&) = delete;

  // Computes visibility from the depth texture; leaves its FBO bound.
  void run(const glm::mat4& projection, float radius, float strength);
  GLuint texture() const { return texture_; }
  std::int64_t bytes() const { return static_cast<std::int64_t>(width_) * height_; }

 private:
  const gl::Functions& gl_;
  int width_, height_;
  GLuint depth_ = 0, vao_ = 0, texture_ = 0, fbo_ = 0, program_ = 0;
  GLint u_projection_ = -1, u_inv_projection_ = -1, u_texel_ = -1, u_radius_ = -1, u_strength_ = -1;
};

// A colour texture with its FBO (post targets); throws std::runtime_error when incomplete.
struct ColorTarget {
  GLuint texture = 0;
  GLuint fbo = 0;
  int width = 0;
  int height = 0;
  std::int64_t bytes = 0;
};
ColorTarget make_color_target(const gl::Functions& gl, GLenum internal_format, int width,
                              int height, const char* name);
void destroy_color_target(const gl::Functions& gl, ColorTarget& target);

}  // namespace frameplan::render
