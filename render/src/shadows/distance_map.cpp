#include "distance_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/geometric.hpp>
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

constexpr float kPi = 3.14159265358979f;
// One view holds every caster when their cone's half-angle is at most this (a cube face's
// is 45 degrees; past 40 the cube's fitted faces spend fewer texels per degree).
constexpr float kSingleViewMaxHalfAngle = 40.0f * kPi / 180.0f;

// The GL cube map face order (+X, -X, +Y, -Y, +Z, -Z), as views from the light.
const glm::vec3 kFaceDir[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
const glm::vec3 kFaceUp[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};

using Rect = FaceRect;
constexpr Rect kEmptyRect{1, -1, 1, -1};

// The range of a sphere's projection along one image axis: planes through the light
// (axis = k z) tangent to the sphere, in view units (x / z), infinite past 90 degrees.
void tangent_range(float a, float z, float r, float& lo, float& hi) {
  const float phi = std::atan2(a, z);
  const float delta = std::asin(std::min(1.0f, r / std::sqrt(a * a + z * z)));
  lo = phi - delta <= -0.5f * kPi ? -1e30f : std::tan(phi - delta);
  hi = phi + delta >= 0.5f * kPi ? 1e30f : std::tan(phi + delta);
}

// The part of the view (NDC of a square frustum of half-angle `half`) the spheres fall in,
// clipped to the view; empty when none does.
Rect fit_rect(const glm::mat4& view, float half, std::span<const glm::vec4> spheres) {
  const float scale = 1.0f / std::tan(half);
  Rect out = kEmptyRect;
  for (const glm::vec4& s : spheres) {
    const glm::vec3 c = glm::vec3(view * glm::vec4(glm::vec3(s), 1.0f));
    const float z = -c.z, r = s.w;
    if (z <= -r) continue;  // wholly behind the light
    Rect one{-1.0f, 1.0f, -1.0f, 1.0f};
    if (z > r) {  // wholly in front: bounded
      tangent_range(c.x, z, r, one.x0, one.x1);
      tangent_range(c.y, z, r, one.y0, one.y1);
      one = {std::max(-1.0f, one.x0 * scale), std::min(1.0f, one.x1 * scale),
             std::max(-1.0f, one.y0 * scale), std::min(1.0f, one.y1 * scale)};
      if (one.empty()) continue;
    }
    out = out.empty() ? one
                      : Rect{std::min(out.x0, one.x0), std::max(out.x1, one.x1),
                             std::min(out.y0, one.y0), std::max(out.y1, one.y1)};
  }
  return out;
}

// `rect` grown by a margin of texels and clipped to the view.
Rect grow_rect(Rect rect, int size) {
  const float margin_x = 1.5f * (rect.x1 - rect.x0) / static_cast<float>(size);
  const float margin_y = 1.5f * (rect.y1 - rect.y0) / static_cast<float>(size);
  rect = {std::max(-1.0f, rect.x0 - margin_x), std::min(1.0f, rect.x1 + margin_x),
          std::max(-1.0f, rect.y0 - margin_y), std::min(1.0f, rect.y1 + margin_y)};
  // Never thinner than a thousandth of the view: a sphere seen edge-on still has texels.
  const float min_extent = 1e-3f;
  if (rect.x1 - rect.x0 < min_extent) rect.x1 = rect.x0 + min_extent;
  if (rect.y1 - rect.y0 < min_extent) rect.y1 = rect.y0 + min_extent;
  return rect;
}

// Clip from world for the part `rect` (already grown) of a square view, mapped onto the
// whole of NDC.
glm::mat4 rect_view_proj(const glm::mat4& view, float half, Rect rect, float near_plane,
                         float far_plane) {
  glm::mat4 crop(1.0f);
  crop[0][0] = 2.0f / (rect.x1 - rect.x0);
  crop[1][1] = 2.0f / (rect.y1 - rect.y0);
  crop[3][0] = -(rect.x0 + rect.x1) / (rect.x1 - rect.x0);
  crop[3][1] = -(rect.y0 + rect.y1) / (rect.y1 - rect.y0);
  return crop * glm::perspective(2.0f * half, 1.0f, near_plane, far_plane) * view;
}

// A cone (axis, half-angle) from the light holding every sphere: each sphere's cone merged
// in turn into the smallest cone holding both; false when a sphere holds the light or the
// cone reaches 90 degrees.
bool bounding_cone(glm::vec3 light, std::span<const glm::vec4> spheres, glm::vec3& axis,
                   float& half) {
  bool first = true;
  for (const glm::vec4& s : spheres) {
    const glm::vec3 to = glm::vec3(s) - light;
    const float d = glm::length(to);
    if (!(d > s.w * 1.001f)) return false;
    const glm::vec3 b = to / d;
    const float beta = std::asin(s.w / d);
    if (first) {
      axis = b;
      half = beta;
      first = false;
      continue;
    }
    const float gamma = std::acos(std::clamp(glm::dot(axis, b), -1.0f, 1.0f));
    if (gamma + beta <= half) continue;  // already inside
    if (gamma + half <= beta) {         // holds the cone so far
      axis = b;
      half = beta;
      continue;
    }
    const float merged = 0.5f * (half + beta + gamma);
    if (merged >= 0.5f * kPi) return false;
    const glm::vec3 perp = b - axis * glm::dot(axis, b);
    const float turn = merged - half;
    if (glm::length(perp) > 1e-6f) axis = glm::normalize(axis * std::cos(turn) + glm::normalize(perp) * std::sin(turn));
    half = merged;
  }
  return !first;
}

}  // namespace

std::vector<glm::vec4> caster_spheres(const ShadowGeometry& geometry) {
  std::vector<glm::vec4> out;
  if (geometry.mesh == nullptr) return out;
  const Bounds b = bounds(*geometry.mesh);
  const float radius = 0.5f * glm::length(b.max - b.min);
  for (const ObjectInstance& o : geometry.objects) {
    const glm::mat4& m = o.world_from_object;
    const float scale = std::max({glm::length(glm::vec3(m[0])), glm::length(glm::vec3(m[1])),
                                  glm::length(glm::vec3(m[2]))});
    out.emplace_back(glm::vec3(m * glm::vec4(b.centre(), 1.0f)), radius * scale * 1.001f);
  }
  return out;
}

std::array<FaceRect, 6> fit_face_rects(glm::vec3 light, std::span<const glm::vec4> spheres,
                                       int size, bool fit) {
  std::array<FaceRect, 6> out;
  if (!fit) return out;
  for (int face = 0; face < 6; ++face) {
    const glm::mat4 view = glm::lookAt(light, light + kFaceDir[face], kFaceUp[face]);
    const Rect rect = fit_rect(view, 0.25f * kPi, spheres);
    out[static_cast<std::size_t>(face)] = rect.empty() ? kEmptyRect : grow_rect(rect, size);
  }
  return out;
}

DistanceViews cube_face_views(glm::vec3 light, const std::array<FaceRect, 6>& rects,
                              float near_plane, float far_plane, bool layer_per_face) {
  DistanceViews v;
  for (int face = 0; face < 6; ++face) {
    const Rect& rect = rects[static_cast<std::size_t>(face)];
    if (rect.empty()) continue;
    const int layer = layer_per_face ? face : v.layers;
    const glm::mat4 view = glm::lookAt(light, light + kFaceDir[face], kFaceUp[face]);
    v.face_layer[face] = layer;
    v.view_proj[layer] = rect_view_proj(view, 0.25f * kPi, rect, near_plane, far_plane);
    v.layers = layer + 1;
  }
  return v;
}

DistanceViews fit_distance_views(glm::vec3 light, std::span<const glm::vec4> spheres, int size,
                                 bool fit, float near_plane, float far_plane) {
  const float face_half = 0.25f * kPi;
  if (fit) {
    glm::vec3 axis(0.0f, 0.0f, 1.0f);
    float half = 0;
    if (bounding_cone(light, spheres, axis, half) && half <= kSingleViewMaxHalfAngle) {
      const glm::vec3 up = std::abs(axis.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
      const glm::mat4 view = glm::lookAt(light, light + axis, up);
      const float view_half = std::min(half * 1.02f + 0.002f, face_half);
      const Rect rect = fit_rect(view, view_half, spheres);
      if (!rect.empty()) {
        DistanceViews v;
        v.single = true;
        v.layers = 1;
        v.view_proj[0] = rect_view_proj(view, view_half, grow_rect(rect, size), near_plane, far_plane);
        return v;
      }
    }
  }
  return cube_face_views(light, fit_face_rects(light, spheres, size, fit), near_plane, far_plane);
}

DistanceMap::~DistanceMap() {
  if (gl_ == nullptr) return;
  if (texture_) gl_->DeleteTextures(1, &texture_);
  if (fbo_) gl_->DeleteFramebuffers(1, &fbo_);
  if (depth_rb_) gl_->DeleteRenderbuffers(1, &depth_rb_);
  if (program_) gl_->DeleteProgram(program_);
}

void DistanceMap::setup(const ShadowSetup& setup, int size, float slope_bias, bool fit) {
  const gl::Functions& gl = *setup.gl;
  gl_ = &gl;
  setup_ = setup;
  size_ = size;
  slope_bias_ = slope_bias;
  fit_ = fit;
  far_ = distance_far_plane(setup.room_size);
  spheres_ = caster_spheres(setup.geometry);
  program_ = build_program(gl, kDistanceVertex, kDistanceFragment, "distance map");
  u_face_view_proj_ = gl.GetUniformLocation(program_, "u_face_view_proj");
  u_light_ = gl.GetUniformLocation(program_, "u_light");
  u_slope_ = gl.GetUniformLocation(program_, "u_slope");
  texture_ = make_distance_array_texture(gl, size);
  gl.GenRenderbuffers(1, &depth_rb_);
  gl.BindRenderbuffer(GL_RENDERBUFFER, depth_rb_);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, size, size);
  gl.GenFramebuffers(1, &fbo_);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb_);
  gl.FramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, texture_, 0, 0);
  const GLenum draw_buffer = GL_COLOR_ATTACHMENT0;
  gl.DrawBuffers(1, &draw_buffer);
  const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
  gl.BindFramebuffer(GL_FRAMEBUFFER, setup.target_framebuffer);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    throw std::runtime_error("shadows: the " + std::to_string(size) +
                             "^2 R32F distance map framebuffer is incomplete");
  }
  views_.texture = texture_;
}

int DistanceMap::render(glm::vec3 light) {
  const gl::Functions& gl = *gl_;
  const GLuint texture = views_.texture;
  views_ = fit_distance_views(light, spheres_, size_, fit_, kDistanceNearPlane, far_);
  views_.texture = texture;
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
  for (int layer = 0; layer < views_.layers; ++layer) {
    gl.FramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, texture_, 0, layer);
    gl.ClearBufferfv(GL_COLOR, 0, far_value);
    gl.Clear(GL_DEPTH_BUFFER_BIT);
    gl.UniformMatrix4fv(u_face_view_proj_, 1, GL_FALSE, glm::value_ptr(views_.view_proj[layer]));
    draw_casters(gl, setup_.geometry);
    if (!setup_.geometry.objects.empty()) ++draws;
  }
  gl.DepthMask(GL_FALSE);
  gl.Enable(GL_CULL_FACE);
  gl.BindFramebuffer(GL_FRAMEBUFFER, setup_.target_framebuffer);
  gl.Viewport(0, 0, setup_.width, setup_.height);
  return draws;
}

void DistanceMap::read_layer(int layer, float* out) {
  const gl::Functions& gl = *gl_;
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl.FramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, texture_, 0, layer);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
  gl.ReadPixels(0, 0, size_, size_, GL_RED, GL_FLOAT, out);
  gl.BindFramebuffer(GL_FRAMEBUFFER, setup_.target_framebuffer);
}

}  // namespace frameplan::render::shadows
