// A point light's distance map (shadow_technique.h DistanceViews), rendered per light and
// frame: shared by shadow_map, chan_durand and mccool (private to render/src/shadows/).
//
// Fitted to the casters (the default): a map spends its texels where the casters are.
// Each caster instance is bounded by a sphere; when every sphere lies outside the light
// and together they subtend a cone narrower than a cube face, one square perspective view
// along the cone, its frustum fitted to the spheres' projected bounds, holds them all.
// Otherwise the map is a cube, but only the faces some caster reaches are rendered, each
// face's frustum fitted to the projected bounds of the casters in it. A small caster far
// from its light so gets the whole map's resolution rather than the few texels of a
// 90-degree face it would cover. Unfitted: the whole cube, six full faces.
#pragma once

#include <array>
#include <span>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "gl_util.h"

namespace frameplan::render::shadows {

// Each caster instance's bounding sphere (xyz centre, w radius, world units).
std::vector<glm::vec4> caster_spheres(const ShadowGeometry& geometry);

// The part of each cube face (+X, -X, +Y, -Y, +Z, -Z; in the face's view, x / z and y / z
// in [-1, 1], the GL cube map's sc / ma and tc / ma) that casters bounded by `spheres`
// fall in, grown by a margin of a texel and a half at `size` texels per edge; x0 > x1
// where no caster falls. Unfitted (`fit` false): every face whole.
struct FaceRect {
  float x0 = -1, x1 = 1, y0 = -1, y1 = 1;
  bool empty() const { return !(x0 < x1 && y0 < y1); }
};
std::array<FaceRect, 6> fit_face_rects(glm::vec3 light, std::span<const glm::vec4> spheres,
                                       int size, bool fit);

// The views of the cube faces whose rect is not empty, each cropped to its rect: packed
// into layers 0, 1, ... in face order, or (`layer_per_face`) each face in the layer of its
// own index, as a table uploaded face by face is (thakur).
DistanceViews cube_face_views(glm::vec3 light, const std::array<FaceRect, 6>& rects,
                              float near_plane, float far_plane, bool layer_per_face = false);

// The views for `light` over casters bounded by `spheres`: fitted (one view when the
// casters subtend less than a cube face, else the faces of fit_face_rects), or the six
// full cube faces when `fit` is false. `size` texels per view edge.
DistanceViews fit_distance_views(glm::vec3 light, std::span<const glm::vec4> spheres, int size,
                                 bool fit, float near_plane, float far_plane);

// The views' depth range from the light: the near plane, and the far plane for a room of
// edge `room_size` (past its farthest corner).
inline constexpr float kDistanceNearPlane = 0.05f;
inline float distance_far_plane(float room_size) { return 4.0f * room_size; }

class DistanceMap {
 public:
  ~DistanceMap();
  // `size` texels per view edge.
  void setup(const ShadowSetup& setup, int size, float slope_bias, bool fit);
  // Chooses the views for `light`, renders the casters' distances into them and rebinds
  // the renderer's framebuffer and viewport. Returns the draw calls made.
  int render(glm::vec3 light);
  const DistanceViews& views() const { return views_; }
  // Layer `layer` of the last render, size^2 distances, bottom row first.
  void read_layer(int layer, float* out);

 private:
  const gl::Functions* gl_ = nullptr;
  ShadowSetup setup_;
  int size_ = 0;
  float slope_bias_ = 0;
  bool fit_ = true;
  float far_ = 400.0f;
  std::vector<glm::vec4> spheres_;
  DistanceViews views_;
  GLuint texture_ = 0, fbo_ = 0, depth_rb_ = 0, program_ = 0;
  GLint u_face_view_proj_ = -1, u_light_ = -1, u_slope_ = -1;
};

}  // namespace frameplan::render::shadows
