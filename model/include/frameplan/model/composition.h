// A frame's predicted time from its parts, and capacity planning on top of it.
//
// A frame = the base frame + the increment of each variant the spec calls for
// (models_file.h). How the parts combine is a property of the machine: `kSum` (every part
// on the critical path, as on llvmpipe where "GPU" work runs on the CPU cores) or
// `kPipelined` (CPU-side variants overlap GPU-side ones, frame = max of the two sums).
// Which holds is checked against full-frame runs, not assumed: fit_models records it in
// the models file (`composition`, with the evidence), and on llvmpipe every shadow-variant
// row of the reference dataset is a full frame that the sum of the base and the increment
// predicts (tests/model/reference_dataset_test.cpp); the larger part alone (overlap) misses
// it by far. Increments see the base's prediction as
// their offset (their scatter is relative to the whole frame, as fitted). Speed factors
// answer what-if questions: a GPU twice as fast divides the GPU-side parts by 2.
// CPU-side parts are the variants that run on the CPU: physics.cpu.*, particles.cpu.*
// and reflection.medium (the CPU-rendered cube map); the rest, base included, is GPU-side.
#pragma once

#include <string>
#include <vector>

#include "frameplan/model/fit.h"
#include "frameplan/model/models_file.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::model {

enum class Composition { kSum, kPipelined };

struct Scaling {
  double gpu_speed = 1;
  double cpu_speed = 1;
  std::string validate() const;
};

struct PartPrediction {
  std::string variant;  // "frame.base", "shadows.shadow_map", ...
  bool cpu_side = false;
  bool modelled = false;  // false: no model for it in the file (its cost is not counted)
  Prediction cost;        // after scaling
};

struct FramePrediction {
  std::vector<PartPrediction> parts;  // base first
  double frame_ms = 0, low_ms = 0, high_ms = 0;
  double fps = 0;
  std::vector<std::string> unmodelled;  // variants the spec calls for without a model
};

bool is_cpu_side(const std::string& variant);

// Predicts the spec with its fixed variants; `chosen` overrides (subsystem -> variant id,
// without prefix), which is how `auto` subsystems get a variant.
FramePrediction predict_frame(const ModelsFile& models, const scene::SceneSpec& spec,
                              const std::map<scene::Subsystem, std::string>& chosen = {},
                              Composition composition = Composition::kSum,
                              const Scaling& scaling = {});

struct SubsystemPlan {
  scene::Subsystem subsystem;
  std::string variant;  // the best quality that fits, or the lowest modelled if none fits
  bool fits = false;
  bool fixed_by_spec = false;
};

struct CapacityLimit {
  std::string variant;
  std::string quantity;    // "lights", "objects", "particles"
  long long largest = -1;  // -1: not even 0 fits
  // The count fits at the spec's maximum (scene_spec.h kMax*): no model in the frame
  // grows with it enough to miss the target, so `largest` is that maximum, not a limit.
  bool at_maximum = false;
};

// One change to the scene or the machine that the models predict meets the target, where
// the planned frame does not: the frame with it, and its interval.
struct Remedy {
  std::string kind;    // "resolution", "subsystems off", "lights", "objects", "particles", "gpu speed", "cpu speed"
  std::string change;  // what to do, in words: "640x360", "shading off, post off", "at most 3 lights", "2.1x"
  FramePrediction frame;
};

struct Plan {
  double target_fps = 0;
  double budget_ms = 0;
  std::vector<SubsystemPlan> subsystems;
  FramePrediction frame;  // with the planned variants
  std::vector<CapacityLimit> limits;
  // Where the planned frame misses the target: each single change that would meet it with
  // the planned variants (the largest resolution of the same aspect; the fewest subsystems
  // off, costliest first; the most lights, objects or particles; the GPU-side or CPU-side
  // speed-up). Empty when the frame meets the target.
  std::vector<Remedy> remedies;
};

// Greedy in catalog order: each `auto` subsystem, in turn, takes the highest-quality
// modelled variant that keeps the frame within budget with the others as chosen so far
// (unplanned ones at their lowest modelled variant).
Plan plan_frame(const ModelsFile& models, const scene::SceneSpec& spec, double target_fps,
                Composition composition = Composition::kSum, const Scaling& scaling = {});

}  // namespace frameplan::model
