// Shadow accuracy: how many pixels a shadow algorithm classifies differently from the CPU
// ray-cast reference (reference_raycast.h), per light, and what its frame costs.
//
// The frame is rendered with the algorithm; right after each light's shadow step the
// technique's mark is read back (the stencil, or for a cube-distance mark the same test
// the lit pass makes, turned into a stencil), and each pixel's world position is
// reconstructed from the depth buffer of the ambient pass and a segment cast to the light
// through a BVH over the casters (the room's walls, a convex box around the lights, never
// stand in between).
// A pixel counts as a mismatch when the two disagree. The frame time is the median of
// `timed_frames` frames rendered without the read-back.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "frameplan/render/image.h"
#include "frameplan/render/platform.h"
#include "frameplan/render/shadows/settings.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::render {

struct AccuracyOptions {
  PlatformKind platform = PlatformKind::kOsmesa;
  std::int64_t frame = 2;      // the frame measured
  int timed_frames = 5;        // for frame_ms (after one warm-up frame); 0: no timing
  // Segment start offset from the surface, in world units (steps past the depth
  // buffer's reconstruction error).
  float ray_offset = 0.05f;
  ShadowSettings settings;
  // Keep a classification image per light (LightAccuracy::classes).
  bool keep_images = false;
  // glGetError after every pass of the measured frame (a GL error throws).
  bool check_errors = true;
  std::string validate() const;
};

struct LightAccuracy {
  std::int64_t pixels = 0;
  std::int64_t mismatched = 0;
  std::int64_t false_lit = 0;       // lit by the algorithm, shadowed in the reference
  std::int64_t false_shadowed = 0;  // the other way round
  std::int64_t reference_shadowed = 0;
  // With keep_images, upright: grey = both lit, dark = both shadowed, red = false lit,
  // blue = false shadowed.
  Image classes;
  double mismatch_share() const {
    return pixels > 0 ? static_cast<double>(mismatched) / static_cast<double>(pixels) : 0.0;
  }
};

struct ShadowAccuracy {
  std::string variant;
  std::vector<LightAccuracy> lights;
  double mismatch_share = 0;      // over all lights' pixels
  double max_light_share = 0;     // the worst light
  double frame_ms = 0;            // median, 0 when not timed
  double fps = 0;
};

// `variant`: a shadow variant id make_shadow_technique builds, or "none" (every pixel
// lit). Throws std::invalid_argument for bad options or an unknown variant,
// PlatformError when the platform cannot start.
ShadowAccuracy measure_shadow_accuracy(const scene::SceneSpec& spec, std::string_view variant,
                                       const AccuracyOptions& options = {});

}  // namespace frameplan::render
