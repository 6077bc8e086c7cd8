// Scene specs of the quality grouping tests: 160x90, the car mesh, a few
// objects and lights, one subsystem named.
#pragma once

#include <string>

#include "frameplan/scene/catalog.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::render::testing {

inline scene::SceneSpec grouping_scene(scene::Subsystem subsystem, const std::string& variant,
                                       int static_lights = 2, int dynamic_lights = 2) {
  scene::SceneSpec spec;
  spec.width = 160;
  spec.height = 90;
  spec.seed = 7;
  spec.mesh = "car";
  spec.objects = 4;
  spec.static_lights = static_lights;
  spec.dynamic_lights = dynamic_lights;
  spec.caster_distance = 18;
  if (!variant.empty()) spec.effects[subsystem] = scene::EffectChoice{false, variant};
  return spec;
}

}  // namespace frameplan::render::testing
