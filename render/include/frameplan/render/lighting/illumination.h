// Local illumination groupings (CLAIMS.md LI, Table 4.5; C8, T4.6), built by the
// renderer when a spec names `illumination` (renderer.h). Per-pixel Lambert diffuse in
// both (plus the shading grouping's model when the spec also names shading):
//   low   only the `low_max_lights` most important lights get a lighting pass each
//         frame; importance is a light's contribution at the focus point (the camera's
//         target): luminance(colour) x 1 / (1 + (d / range)^2), ties to the lower index.
//   high  every light, each attenuated by the occlusion of local lights: the objects'
//         bounding spheres (the first `max_occluders`, scaled by `occluder_scale`) cut the
//         segment from the fragment to the light, each giving a soft visibility
//         smoothstep(0.5 r, r, closest distance of the segment to its centre); a sphere
//         that contains the fragment (its own object) does not occlude it.
#pragma once

#include <cstdint>
#include <span>

#include <glm/vec3.hpp>

#include "frameplan/render/scene_script.h"

namespace frameplan::render {

struct IlluminationSettings {
  int low_max_lights = 8;      // default 8, in [1, 1024]
  int max_occluders = 32;      // high, in [0, 4096]
  float occluder_scale = 0.7f; // high: sphere radius / object bounding radius, in (0, 2]
  // Throws std::invalid_argument naming the field and its range.
  void validate() const;
};

// Importance of `light` at `focus` (see above).
float light_importance(const PointLight& light, glm::vec3 focus);

// Writes to `out` the indices of the min(max_lights, lights.size(), out.size()) most
// important lights at `focus`, most important first, and returns how many. Allocates
// nothing (partial insertion sort into `out`).
int select_important_lights(std::span<const PointLight> lights, glm::vec3 focus, int max_lights,
                            std::span<int> out);

}  // namespace frameplan::render
