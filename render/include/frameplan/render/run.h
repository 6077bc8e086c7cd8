// run_scene: render a spec for a number of frames and summarise the times and counters
// (what `frameplan run` prints).
//
// Frames 0 .. warmup-1 are rendered and dropped, frames warmup .. warmup+frames-1 are
// timed. Medians and MADs (median absolute deviation, unscaled) are over the timed
// frames; counters are the last frame's (they are the same every frame up to the
// lights' motion). The image is the last frame, frame warmup + frames - 1.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "frameplan/render/frame_stats.h"
#include "frameplan/render/image.h"
#include "frameplan/render/platform.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::render {

struct RunOptions {
  PlatformKind platform = PlatformKind::kOsmesa;
  int frames = 60;
  int warmup = 5;
  bool time_passes = true;
  bool check_errors = false;
  bool keep_image = true;
  // "ok" or what is wrong.
  std::string validate() const;
};

struct Statistic {
  double median = 0;
  double mad = 0;
};

struct RunSummary {
  std::string platform;      // "osmesa" | "egl"
  std::string gl_renderer;
  std::string gl_version;
  std::string mesh;
  int width = 0;
  int height = 0;
  int lights = 0;
  int objects = 0;
  std::int64_t mesh_triangles = 0;
  // The shadow variant rendered ("none" when the spec calls for no shadows or for
  // `none`), and a note when the spec asked for `auto`, which run_scene does not resolve
  // (the selector does): it then renders without shadows and says so here.
  std::string shadow_technique = "none";
  std::string shadow_note;
  int frames = 0;
  int warmup = 0;
  bool time_passes = true;
  Statistic frame_ms;
  Statistic ambient_ms;
  Statistic shadow_ms;
  Statistic lighting_ms;
  Statistic reflection_ms;  // 0 unless the spec names reflection
  Statistic post_ms;        // 0 unless the spec names post
  double fps = 0;  // 1000 / median frame_ms
  FrameCounters counters;  // of the last frame
  GroupingCounters groupings;  // of the last frame: what the named groupings built and did
  std::vector<double> frame_times_ms;  // every timed frame, in order
  Image image;  // the last frame (empty unless keep_image)
};

// A spec that calls for shadows with a fixed variant is rendered with that variant
// (shadows/factory.h); with `auto` it renders without shadows (see shadow_note).
// Throws std::invalid_argument for bad options or a shadow variant this build does not
// render, ObjError / scene::SpecError for a bad mesh, PlatformError when the platform
// cannot start.
RunSummary run_scene(const scene::SceneSpec& spec, const RunOptions& options);

Statistic median_and_mad(std::vector<double> values);

}  // namespace frameplan::render
