// Small scene specs shared by the render tests (160x90 keeps llvmpipe fast).
#pragma once

#include "frameplan/scene/scene_spec.h"

namespace frameplan::render::testing {

inline scene::SceneSpec small_scene(const char* mesh = "car", int static_lights = 1,
                                    int dynamic_lights = 1, int objects = 1) {
  scene::SceneSpec spec;
  spec.width = 160;
  spec.height = 90;
  spec.seed = 5;
  spec.mesh = mesh;
  spec.objects = objects;
  spec.static_lights = static_lights;
  spec.dynamic_lights = dynamic_lights;
  spec.caster_distance = 15;
  return spec;
}

}  // namespace frameplan::render::testing
