// Post-processing groupings (CLAIMS.md PP, Table 4.12; C12, T4.13), built by the
// renderer when a spec names `post` (renderer.h). The scene is rendered into colour and
// depth textures and composited into the output target by one full-screen pass:
//   low     bloom at minimal intensity (bright pass at half resolution, separable
//           9-tap gaussian, added x bloom_low) + displacement mapping (the image is
//           sampled through a procedural displacement map, displacement_px pixels).
//   medium  low + screen-space ambient occlusion (from the depth texture) + bloom at
//           high intensity (x bloom_high).
//   high    medium + depth of field (circle of confusion from depth around the focus
//           distance, 16-tap disc gather) + a halo around each light (the lights are the
//           emissive objects), where the light is not hidden by the depth buffer.
// Motion blur (4.3.7) is an option on any level: velocity from reprojecting the depth
// with the previous frame's camera, 8 taps along it.
#pragma once

#include <optional>

namespace frameplan::render {

struct PostSettings {
  bool motion_blur = false;
  float bloom_threshold = 0.8f;     // in [0, 1e6]
  float bloom_low = 0.15f;          // in [0, 100]
  float bloom_high = 1.0f;          // in [0, 100]
  float displacement_px = 1.5f;     // in [0, 64]
  // Depth of field: focus distance in world units along the view (default: the
  // distance to the camera's target), aperture scales the blur, max_blur_px caps it.
  std::optional<float> focus_distance;  // > 0
  float aperture = 6.0f;             // in [0, 1000]
  float max_blur_px = 6.0f;          // in [0, 32]
  float halo_intensity = 0.6f;       // in [0, 100]
  float halo_radius_px = 14.0f;      // in (0, 1000]
  // Throws std::invalid_argument naming the field and its range.
  void validate() const;
};

}  // namespace frameplan::render
