// Which quality groupings a spec names and the GLSL #define headers they compile with
// (private to render/src/; renderer.h describes the groupings).
#pragma once

#include <string>

#include "frameplan/scene/scene_spec.h"

namespace frameplan::render {

struct GroupingPlan {
  // -1: not named (or `auto`); else the catalog's quality rank (0 = low).
  int shading = -1;       // low, medium, high, very_high
  int illumination = -1;  // low, high
  int reflection = -1;    // low, medium, high
  int post = -1;          // low, medium, high

  bool any() const { return shading >= 0 || illumination >= 0 || reflection >= 0 || post >= 0; }
  bool grouped_lighting() const { return shading >= 0 || illumination >= 0; }
  bool light_map() const { return shading == 0 || shading == 1; }
  bool scene_ssao() const { return shading >= 2; }
  bool hdr() const { return shading >= 3; }
  bool post_ssao() const { return post >= 1; }
  bool ssao() const { return scene_ssao() || post_ssao(); }
  // The scene target is sampled (depth for SSAO, DOF, halos; colour for post/tone map).
  bool scene_textures() const { return ssao() || post >= 0 || hdr(); }
  // A composite pass writes an output target.
  bool output_target() const { return post >= 0 || hdr(); }
};

// Throws std::invalid_argument for a variant id the catalog does not know.
GroupingPlan make_grouping_plan(const scene::SceneSpec& spec);

// "#version 450 core" and the #defines (shading_shaders.h) of the base or a lit program.
std::string shading_header(const GroupingPlan& plan, bool lit, bool shadow_distance);
// Of the composite pass (post_shaders.h).
std::string composite_header(const GroupingPlan& plan, bool motion_blur);

}  // namespace frameplan::render
