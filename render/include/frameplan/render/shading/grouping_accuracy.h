// What accuracy costs in time for the quality groupings (CLAIMS.md SQ, LI, RR,
// PP): each grouping of one subsystem (shading, illumination, reflection or post)
// rendered on the same spec, its image compared with the subsystem's highest grouping
// (PSNR and SSIM, image_metrics.h) beside its median frame time.
//
// Per grouping: a renderer on the spec with effects[subsystem] = that grouping (the
// other effects of the spec as they are), frame `frame` read back for the comparison,
// then `timed_frames` frames from frame + 1 timed with pass timing off (wall clock,
// glFinish at both edges, docs/design.md 3); the median and MAD are over those.
#pragma once

#include <string>
#include <vector>

#include "frameplan/render/platform.h"
#include "frameplan/render/renderer.h"
#include "frameplan/render/run.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::render {

struct GroupingAccuracyOptions {
  PlatformKind platform = PlatformKind::kOsmesa;
  int frame = 2;         // >= 0
  int timed_frames = 5;  // >= 1
  RendererOptions renderer;  // time_passes and check_errors are overridden (off)
};

struct GroupingAccuracy {
  std::string variant;     // catalog id, e.g. "medium"
  bool reference = false;  // the subsystem's highest grouping (what the others are compared with)
  double psnr_db = 0;      // +infinity for the reference itself
  double ssim = 0;         // 1 for the reference
  Statistic frame_ms;
  double fps = 0;          // 1000 / median frame_ms
};

// `variants`: the groupings to measure, lowest first in the result (empty: every one of
// the subsystem). Throws std::invalid_argument for a subsystem other than shading,
// illumination, reflection or post, an unknown variant or bad options.
std::vector<GroupingAccuracy> measure_grouping_accuracy(const scene::SceneSpec& spec,
                                                        scene::Subsystem subsystem,
                                                        const std::vector<std::string>& variants,
                                                        const GroupingAccuracyOptions& options);

}  // namespace frameplan::render
