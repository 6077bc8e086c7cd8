// Shadow accuracy: how well a shadow algorithm finds, per light, the shadow the CPU
// ray-cast reference (reference_raycast.h) casts, and what its frame costs.
//
// The frame is rendered with the algorithm. After the ambient pass the scene is drawn
// once more into float targets holding each pixel's world position and shading normal,
// exactly as the lit pass interpolates them; right after each light's shadow step the
// technique's mark is read back (the stencil, or for a distance-map mark the same test
// the lit pass makes, turned into a stencil), and from each pixel's position a segment is
// cast to the light through a BVH over the casters (the room's walls, a convex box around
// the lights, never stand in between).
//
// The question "is this pixel in this light's shadow" only means something where the
// answer changes the image: where the surface faces the light as the lit pass decides it
// (its triangle faces the light, and its interpolated normal too: n.l > 0) and the
// light's unshadowed contribution there, attenuation x n.l, reaches half an 8-bit display
// step. Elsewhere (the far side of a caster, the terminator, beyond the light's reach)
// lit and shadowed look alike, and the pixel is not counted. A triangle facing away from
// the light whose interpolated normal still faces it (the terminator of a smooth mesh) is
// unlit in the lit pass: it lies in its own mesh's shadow, which the ray cast finds and
// the volume algorithms, whose caps are the light-facing triangles, do not mark.
//
// Over the counted pixels each light gets the confusion of shadowed/lit against the
// reference: the share of the true shadow found (recall), the share of the drawn shadow
// that is real (precision) and their intersection over union. These cannot hide a lost
// shadow the way the share of all pixels misclassified (kept beside them) can: a shadow
// covering 2% of the image lost whole is still 98% "right" image-wide, but its recall
// and IoU are 0. The frame time is the median of `timed_frames` frames rendered without
// the read-back.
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

// A light's contribution counts (see above) from this much of full intensity on: half a
// step of an 8-bit display.
inline constexpr double kVisibleContribution = 0.5 / 255.0;

// The confusion of shadowed (positive) against lit, and the measures drawn from it.
// With nothing to find or nothing drawn, recall or precision is 1 (no miss is possible);
// IoU is 1 when both are empty.
struct ShadowConfusion {
  std::int64_t true_shadowed = 0;   // shadowed in both
  std::int64_t false_shadowed = 0;  // shadowed by the algorithm, lit in the reference
  std::int64_t false_lit = 0;       // lit by the algorithm, shadowed in the reference
  std::int64_t true_lit = 0;
  std::int64_t reference_shadowed() const { return true_shadowed + false_lit; }
  std::int64_t drawn_shadowed() const { return true_shadowed + false_shadowed; }
  std::int64_t counted() const { return true_shadowed + false_shadowed + false_lit + true_lit; }
  double recall() const;
  double precision() const;
  double iou() const;
  ShadowConfusion& operator+=(const ShadowConfusion& o);
};

// Where a pixel stands for one light (keep_images).
enum class PixelClass : std::uint8_t {
  kNotDrawn,      // background: nothing drawn
  kFacingAway,    // its triangle faces away from the light: unlit by the lit pass
  kNotCounted,    // its normal faces away, or the light's contribution is below visibility
  kBothLit,
  kBothShadowed,
  kFalseLit,      // lit by the algorithm, shadowed in the reference
  kFalseShadowed  // shadowed by the algorithm, lit in the reference
};

struct LightAccuracy {
  // Every pixel something was drawn on, and the image-wide share misclassified.
  std::int64_t pixels = 0;
  std::int64_t mismatched = 0;
  std::int64_t false_lit = 0;       // lit by the algorithm, shadowed in the reference
  std::int64_t false_shadowed = 0;  // the other way round
  std::int64_t reference_shadowed = 0;
  // Over the counted pixels only (the surface faces the light, its contribution visible).
  ShadowConfusion shadow;
  // With keep_images: each pixel's class, top row first (as Image).
  std::vector<PixelClass> classes;
  double mismatch_share() const {
    return pixels > 0 ? static_cast<double>(mismatched) / static_cast<double>(pixels) : 0.0;
  }
};

struct ShadowAccuracy {
  std::string variant;
  std::vector<LightAccuracy> lights;
  double mismatch_share = 0;      // over all lights' pixels
  double max_light_share = 0;     // the worst light
  ShadowConfusion shadow;         // every light's counted pixels pooled
  // The worst light's IoU and recall among lights whose reference shadow has at least
  // `min_shadow_pixels` counted pixels (1 when none has).
  double min_light_iou(std::int64_t min_shadow_pixels = 1) const;
  double min_light_recall(std::int64_t min_shadow_pixels = 1) const;
  // With keep_images: the frame as rendered (upright), for diff images.
  Image frame;
  double frame_ms = 0;            // median, 0 when not timed
  double fps = 0;
};

// The frame dimmed to grey over a level per class (lit by both light, shadowed by both
// darker, uncounted darkest), the counted pixels the algorithm gets wrong painted over
// it: false lit in red, false shadowed in cyan. Needs an
// accuracy measured with keep_images.
Image shadow_diff_image(const ShadowAccuracy& accuracy, std::size_t light);

// `variant`: a shadow variant id make_shadow_technique builds, or "none" (every pixel
// lit). Throws std::invalid_argument for bad options or an unknown variant,
// PlatformError when the platform cannot start.
ShadowAccuracy measure_shadow_accuracy(const scene::SceneSpec& spec, std::string_view variant,
                                       const AccuracyOptions& options = {});

}  // namespace frameplan::render
