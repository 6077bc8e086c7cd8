// run_scene: render a spec for a number of frames and summarise the times and counters
// (what `frameplan run` prints).
//
// Frames 0 .. warmup-1 are rendered and dropped, frames warmup .. warmup+frames-1 are
// timed. Medians and MADs (median absolute deviation, unscaled) are over the timed
// frames; counters are the last frame's (they are the same every frame up to the
// lights' motion). The image is the last frame, frame warmup + frames - 1.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "frameplan/render/frame_stats.h"
#include "frameplan/render/image.h"
#include "frameplan/render/platform.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::render {

class Renderer;

// What one frame of the spec's simulations did (scene_simulation.h): each subsystem's
// time for its step (GPU steps timed to their end), whether it moved the objects, and its
// work.
struct SimulationStep {
  double physics_ms = 0;
  double particles_ms = 0;  // the update; the drawing is the frame's extras pass
  bool objects_moved = false;
  std::int64_t bodies = 0, contacts = 0;
  std::int64_t particles_live = 0, particles_updated = 0;
};

// The simulations a spec calls for beside the drawing (physics, particles), run each frame
// before it is drawn. Built by RunOptions::simulation once the renderer exists; it may
// draw into the scene (Renderer::set_extra_draw) and move the objects.
class FrameSimulation {
 public:
  virtual ~FrameSimulation() = default;
  virtual SimulationStep step(std::int64_t frame, Renderer& renderer) = 0;
  virtual std::int64_t particles_drawn() const = 0;  // by the last frame's extras pass
  virtual std::string physics_variant() const = 0;    // "cpu.high", "" when none
  virtual std::string particles_variant() const = 0;
};

struct RunOptions {
  PlatformKind platform = PlatformKind::kOsmesa;
  int frames = 60;
  int warmup = 5;
  bool time_passes = true;
  bool check_errors = false;
  bool keep_image = true;
  // Builds the spec's simulations (make_scene_simulation, scene_simulation.h); empty: a
  // spec that calls for physics or particles is drawn without them and the summary says so.
  std::function<std::unique_ptr<FrameSimulation>(Platform&, const scene::SceneSpec&, Renderer&)> simulation;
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
  // The simulations (0 unless the spec names physics or particles): each frame's step,
  // the particles' drawing (the extras pass), and, where physics moved the casters, the
  // shadow technique's rebuild over the moved objects (its setup bakes them).
  std::string physics_variant, particles_variant;  // as simulated; "" when not
  std::string simulation_note;
  Statistic physics_ms;
  Statistic particles_ms;
  Statistic particles_draw_ms;
  Statistic shadow_rebuild_ms;
  SimulationStep last_step;  // of the last frame
  std::int64_t particles_drawn = 0;
  double fps = 0;  // 1000 / median frame_ms
  FrameCounters counters;  // of the last frame
  GroupingCounters groupings;  // of the last frame: what the named groupings built and did
  // Every timed frame, in order: the simulations' steps, any shadow rebuild and the drawn
  // frame.
  std::vector<double> frame_times_ms;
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
