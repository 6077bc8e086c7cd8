// Scene specs for the shadow tests (tests/render/shadows_*_test.cpp): small resolutions,
// placed camera, mesh and lights so each hard case is exactly the case it names.
#pragma once

#include <string>

#include "frameplan/scene/scene_spec.h"

namespace frameplan::render::testing {

// Casters (object 0 at (0, -40, 0), the others beside it) low in the default room (edge
// 100, mesh radius 4), seen from the front and above, lit from close above and the
// sides so their shadows fall large on the floor and on each other.
inline scene::SceneSpec shadow_scene(const std::string& mesh = "car", int static_lights = 1,
                                     int dynamic_lights = 1, int width = 160, int height = 90,
                                     int objects = 2) {
  scene::SceneSpec spec;
  spec.width = width;
  spec.height = height;
  spec.seed = 3;
  spec.mesh = mesh;
  spec.objects = objects;
  spec.static_lights = static_lights;
  spec.dynamic_lights = dynamic_lights;
  spec.caster_distance = 20;
  spec.mesh_position = scene::Vec3{0, -40, 0};
  spec.camera = scene::CameraSpec{{4, -32, 18}, {0, -46, 0}, 60};
  spec.light_positions = {{6, -33, -5}, {-9, -36, 3}, {3, -30, 10}, {-4, -22, -12}};
  return spec;
}

}  // namespace frameplan::render::testing
