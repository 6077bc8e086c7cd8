// The shading groupings' GL resources (private to render/src/): the procedural albedo
// detail (rgb, gloss in a) and normal (rgb) + height (a) textures, and for low and medium
// the room's light map baked from the static lights. Created in setup, bound per pass.
#pragma once

#include <span>
#include <vector>

#include "../gl_functions.h"
#include "frameplan/render/scene_script.h"
#include "frameplan/render/shading/shading_settings.h"
#include "grouping_plan.h"

namespace frameplan::render {

inline constexpr int kAlbedoTextureUnit = 2;
inline constexpr int kNormalHeightTextureUnit = 3;
inline constexpr int kLightMapTextureUnit = 4;
inline constexpr int kProceduralTextureSize = 256;

// Procedural textures, RGBA8, size x size, row-major (deterministic, tiling).
std::vector<std::uint8_t> make_albedo_detail(int size);
std::vector<std::uint8_t> make_normal_height(int size);
// The room's light map: 6 walls side by side (6 texels x texels), RGBA floats, wall
// w = axis * 2 + (inward normal positive ? 0 : 1); texel (i, j) of a wall is at
// (i + 0.5) / texels, (j + 0.5) / texels along its two other axes in order (y, z | x, z
// | x, y) across the room. Each light: Lambert x 1 / (1 + (d / range)^2) x the soft
// occlusion of the spheres (centre, radius) as in lighting/illumination.h.
std::vector<float> bake_light_map(int texels, float room_size, std::span<const PointLight> lights,
                                  std::span<const glm::vec4> spheres);

class ShadingStage {
 public:
  ShadingStage(const gl::Functions& gl, const GroupingPlan& plan, const ShadingSettings& settings,
               float room_size, std::span<const PointLight> static_lights,
               std::span<const glm::vec4> occluders);
  ~ShadingStage();
  ShadingStage(const ShadingStage&) = delete;
  ShadingStage& operator=(const ShadingStage&) = delete;

  void bind() const;
  int textures() const { return light_map_ != 0 ? 3 : 2; }

 private:
  const gl::Functions& gl_;
  GLuint albedo_ = 0, normal_height_ = 0, light_map_ = 0;
};

}  // namespace frameplan::render
