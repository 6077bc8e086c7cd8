#include "grouping_plan.h"

#include <stdexcept>

#include "frameplan/scene/catalog.h"

namespace frameplan::render {
namespace {

int level_of(const scene::SceneSpec& spec, scene::Subsystem s) {
  const auto it = spec.effects.find(s);
  if (it == spec.effects.end() || it->second.automatic) return -1;
  const auto rank = scene::quality_rank(s, it->second.variant);
  if (!rank) {
    throw std::invalid_argument("renderer: effects." + std::string(scene::subsystem_name(s)) +
                                ": unknown variant '" + it->second.variant + "'");
  }
  return *rank;
}

std::string define(const char* name, int value) {
  return std::string("#define ") + name + " " + std::to_string(value) + "\n";
}

}  // namespace

GroupingPlan make_grouping_plan(const scene::SceneSpec& spec) {
  GroupingPlan plan;
  plan.shading = level_of(spec, scene::Subsystem::kShading);
  plan.illumination = level_of(spec, scene::Subsystem::kIllumination);
  plan.reflection = level_of(spec, scene::Subsystem::kReflection);
  plan.post = level_of(spec, scene::Subsystem::kPost);
  return plan;
}

std::string shading_header(const GroupingPlan& plan, bool lit, bool shadow_distance) {
  const int s = plan.shading;
  std::string h = "#version 450 core\n";
  h += define("SHADING", s + 1);
  h += define("LIGHT_MAP", plan.light_map() ? 1 : 0);
  h += define("NORMAL_MAP", s >= 1 ? 1 : 0);
  h += define("SPECULAR", s >= 1 ? 1 : 0);
  h += define("FOG", s >= 1 ? 1 : 0);
  h += define("DETAILED", s >= 2 ? 1 : 0);
  h += define("PARALLAX", s >= 3 ? 1 : 0);
  h += define("HDR", plan.hdr() ? 1 : 0);
  h += define("OCCLUSION", lit && plan.illumination == 1 ? 1 : 0);
  h += define("SHADOW_DISTANCE", shadow_distance ? 1 : 0);
  return h;
}

std::string composite_header(const GroupingPlan& plan, bool motion_blur) {
  std::string h = "#version 450 core\n";
  const bool post = plan.post >= 0;
  h += define("DISPLACE", post ? 1 : 0);
  h += define("BLOOM", post ? 1 : 0);
  h += define("AO", plan.post_ssao() ? 1 : 0);
  h += define("DOF", plan.post >= 2 ? 1 : 0);
  h += define("HALO", plan.post >= 2 ? 1 : 0);
  h += define("MOTION_BLUR", post && motion_blur ? 1 : 0);
  h += define("HDR", plan.hdr() ? 1 : 0);
  return h;
}

}  // namespace frameplan::render
