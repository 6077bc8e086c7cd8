// A cube distance map for one point light (shadow_technique.h kCubeDistance): R32F, each
// texel the distance from the light to the nearest caster in that direction, plus a
// slope-scaled bias. Shared by shadow_map and chan_durand (private to render/src/shadows/).
#pragma once

#include <glm/vec3.hpp>

#include "gl_util.h"

namespace frameplan::render::shadows {

class CubeDistanceMap {
 public:
  ~CubeDistanceMap();
  // `size` texels per face edge.
  void setup(const ShadowSetup& setup, int size, float slope_bias);
  // Renders the casters' distances from `light` into the six faces and rebinds the
  // renderer's framebuffer and viewport. Returns the draw calls made.
  int render(glm::vec3 light);
  GLuint texture() const { return texture_; }
  int size() const { return size_; }

 private:
  const gl::Functions* gl_ = nullptr;
  ShadowSetup setup_;
  int size_ = 0;
  float slope_bias_ = 0;
  float near_ = 0.05f, far_ = 400.0f;
  GLuint texture_ = 0, fbo_ = 0, depth_rb_ = 0, program_ = 0;
  GLint u_face_view_proj_ = -1, u_light_ = -1, u_slope_ = -1;
};

}  // namespace frameplan::render::shadows
