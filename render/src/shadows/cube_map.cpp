#include "cube_map.h"

#include <stdexcept>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>

namespace frameplan::render::shadows {
namespace {

constexpr const char* kDistanceVertex = R"glsl(
#version 450 core
layout(location = 0) in vec3 a_position;
layout(location = 2) in vec4 a_model0;
layout(location = 3) in vec4 a_model1;
layout(location = 4) in vec4 a_model2;
layout(location = 5) in vec4 a_model3;
uniform mat4 u_face_view_proj;
out vec3 v_world;
void main() {
  vec4 world = mat4(a_model0, a_model1, a_model2, a_model3) * vec4(a_position, 1.0);
  v_world = world.xyz;
  gl_Position = u_face_view_proj * world;
}
)glsl";

// Distance plus slope-scaled bias: the larger the distance changes across a texel (a
// surface seen at a grazing angle from the light), the more is added.
constexpr const char* kDistanceFragment = R"glsl(
#version 450 core
in vec3 v_world;
uniform vec3 u_light;
uniform float u_slope;
out vec4 o_distance;
void main() {
  float d = length(v_world - u_light);
  float slope = max(abs(dFdx(d)), abs(dFdy(d)));
  o_distance = vec4(d + u_slope * slope, 0.0, 0.0, 1.0);
}
)glsl";

}  // namespace

CubeDistanceMap::~CubeDistanceMap() {
  if (gl_ == nullptr) return;
  if (texture_) gl_->DeleteTextures(1, &texture_);
  if (fbo_) gl_->DeleteFramebuffers(1, &fbo_);
  if (depth_rb_) gl_->DeleteRenderbuffers(1, &depth_rb_);
  if (program_) gl_->DeleteProgram(program_);
}

void CubeDistanceMap::setup(const ShadowSetup& setup, int size, float slope_bias) {
  const gl::Functions& gl = *setup.gl;
  gl_ = &gl;
  setup_ = setup;
  size_ = size;
  slope_bias_ = slope_bias;
  far_ = 4.0f * setup.room_size;
  program_ = build_program(gl, kDistanceVertex, kDistanceFragment, "cube distance");
  u_face_view_proj_ = gl.GetUniformLocation(program_, "u_face_view_proj");
  u_light_ = gl.GetUniformLocation(program_, "u_light");
  u_slope_ = gl.GetUniformLocation(program_, "u_slope");
  texture_ = make_distance_cube_texture(gl, size);
  gl.GenRenderbuffers(1, &depth_rb_);
  gl.BindRenderbuffer(GL_RENDERBUFFER, depth_rb_);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, size, size);
  gl.GenFramebuffers(1, &fbo_);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb_);
  gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_CUBE_MAP_POSITIVE_X,
                          texture_, 0);
  const GLenum draw_buffer = GL_COLOR_ATTACHMENT0;
  gl.DrawBuffers(1, &draw_buffer);
  const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
  gl.BindFramebuffer(GL_FRAMEBUFFER, setup.target_framebuffer);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    throw std::runtime_error("shadows: the " + std::to_string(size) +
                             "^2 R32F cube map framebuffer is incomplete");
  }
}

int CubeDistanceMap::render(glm::vec3 light) {
  const gl::Functions& gl = *gl_;
  // The GL cube map face order and orientations (+X, -X, +Y, -Y, +Z, -Z).
  static const glm::vec3 kDir[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  static const glm::vec3 kUp[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
  const glm::mat4 projection = glm::perspective(glm::radians(90.0f), 1.0f, near_, far_);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl.Viewport(0, 0, size_, size_);
  gl.UseProgram(program_);
  gl.Uniform3fv(u_light_, 1, glm::value_ptr(light));
  gl.Uniform1f(u_slope_, slope_bias_);
  gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  gl.DepthMask(GL_TRUE);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.Disable(GL_STENCIL_TEST);
  gl.Disable(GL_BLEND);
  const float far_value[4] = {1.0e30f, 0.0f, 0.0f, 1.0f};
  int draws = 0;
  for (int face = 0; face < 6; ++face) {
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0,
                            GL_TEXTURE_CUBE_MAP_POSITIVE_X + static_cast<GLenum>(face), texture_, 0);
    gl.ClearBufferfv(GL_COLOR, 0, far_value);
    gl.Clear(GL_DEPTH_BUFFER_BIT);
    const glm::mat4 view_proj = projection * glm::lookAt(light, light + kDir[face], kUp[face]);
    gl.UniformMatrix4fv(u_face_view_proj_, 1, GL_FALSE, glm::value_ptr(view_proj));
    draw_casters(gl, setup_.geometry);
    if (!setup_.geometry.objects.empty()) ++draws;
  }
  gl.DepthMask(GL_FALSE);
  gl.Enable(GL_CULL_FACE);
  gl.BindFramebuffer(GL_FRAMEBUFFER, setup_.target_framebuffer);
  gl.Viewport(0, 0, setup_.width, setup_.height);
  return draws;
}

}  // namespace frameplan::render::shadows
