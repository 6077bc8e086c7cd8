// Accuracy against time, per subsystem: each variant's error against its reference beside
// what it costs, for the report's accuracy charts.
//
// Decision: measured in the report's own run unless cached files are given. At the
// report's small settings (shadows at 160x90 with 2 lights, the ray cast per pixel on the
// CPU; physics and particles with sim/accuracy.h's default runs) all three are short, so
// `frameplan report` and `validate --report` measure them by default. `--accuracy FILE`
// (repeatable) reads the JSON documents `frameplan accuracy --json` prints instead
// (cached, or measured at another resolution), and `--no-accuracy` leaves the section out
// (the tests do, to stay off the GL path).
//
// Shadows: error = 1 - IoU of the drawn shadow against the ray-cast shadow, every light's
// counted pixels pooled (render/shadows/accuracy.h; a lost shadow cannot hide in it the
// way it hides in the share of all pixels), cost = frame time (ms). Physics: error = RMS position error (m), cost = time per step (ms).
// Particles: error = coverage error (L1 share), cost = time per step (ms).
#pragma once

#include <string>
#include <vector>

#include "frameplan/validate/figures.h"

namespace frameplan::validate {

struct AccuracyPoint {
  std::string variant;  // qualified: "shadows.mccool", "physics.cpu.high"
  double error = 0;
  double cost_ms = 0;
  // Shadows: the map (or table) edge in texels the point was measured at, 0 for the
  // variant's default (render/shadows/settings.h); a variant measured at several makes a
  // series, what its accuracy costs in time per parameter.
  int map_size = 0;
};

struct AccuracySubsystem {
  std::string subsystem;      // "shadows", "physics", "particles"
  std::string error_measure;  // what `error` is
  std::string cost_measure;   // "frame time" or "time per step"
  std::string source;         // the file it came from, or "measured in this run"
  std::vector<AccuracyPoint> points;
  // Where the map-size points come from when not from `source` (the performance
  // database's map-size sweep: map_size_series below).
  std::string series_source;
};

class Measurements;
// The map-size points of `m` that have an IoU (a sweep `bench` ran with "accuracy": true,
// e.g. data/sweeps/shadow_map_size.json) as the shadows' series of what accuracy costs in
// time per parameter: those of the scene (mesh, resolution, lights) most of them share,
// error 1 - IoU, cost the median frame time, one point per variant and size (the fastest
// where several runs measured it), by variant and size. `scene` is set to that scene,
// described. Empty when no point has an IoU.
std::vector<AccuracyPoint> map_size_series(const Measurements& m, std::string& scene);

inline constexpr const char* kShadowErrorMeasure =
    "1 - IoU of the drawn shadow against the ray-cast shadow, lights pooled";

// Parses one `frameplan accuracy --json` document (shadows: "algorithms" with shadow.iou,
// frame_ms and optionally map_size; physics and particles: "levels" with error and
// time_per_step_ms). Unknown keys are ignored. Throws std::invalid_argument naming the
// file and the JSON path of what is missing or mistyped.
AccuracySubsystem read_accuracy_json(const std::string& path);
AccuracySubsystem parse_accuracy_json(const std::string& text, const std::string& source);

// One scatter chart per subsystem: error (y) against cost (x), each point labelled; for
// shadows measured at several map sizes, one more chart with a line per variant through
// its sizes.
FigureSet accuracy_figures(const std::vector<AccuracySubsystem>& subsystems);

}  // namespace frameplan::validate
