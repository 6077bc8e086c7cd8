// How often a subsystem's knowledge base, deciding from the fact database over the models
// (decide.h), selects the best quality that meets the frame budget: the highest-ranked of
// its variants whose predicted frame is within the budget, or the lowest when none is
// (octree_sse only where every light is static: it precomputes its volumes per light).
// Measured on a grid of scenes, so that a knowledge base is judged beyond the thesis's
// replay steps (and a re-tuned one against the thesis's on the same scenes).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "frameplan/model/models_file.h"
#include "frameplan/scene/catalog.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::validate {

class Measurements;

// Frames measured on this machine, by scene and variant: the median frame of the
// configuration with the same mesh, resolution, static and dynamic lights, objects and
// particles, where a performance database (or its CSV export) has one. Only a scene that
// calls for one subsystem can match (the measured configurations run one variant each).
class MeasuredFrames {
 public:
  MeasuredFrames() = default;
  explicit MeasuredFrames(const Measurements& measurements) { add(measurements); }
  // Adds every point of `measurements`; a configuration measured more than once keeps the
  // mean of its medians.
  void add(const Measurements& measurements);
  std::optional<double> frame_ms(const scene::SceneSpec& spec, scene::Subsystem subsystem,
                                 const std::string& variant) const;
  bool empty() const { return by_key_.empty(); }

 private:
  std::map<std::string, std::pair<double, int>> sums_;  // sum of medians, count
  std::map<std::string, double> by_key_;
};

struct BestFitMiss {
  std::string scene;     // its features, "lights=4 caster_distance=45 ..."
  std::string selected;  // what the knowledge base chose ("" when no rule fired)
  std::string best;      // the best quality that meets the budget
};

struct BestFitAgreement {
  std::string subsystem;
  int scenes = 0;
  int agree = 0;
  int no_rule_fired = 0;
  int unsettled = 0;  // the rules alternated (decide.h keeps the best alternative that fits)
  int measured = 0;   // scenes whose best fit rests on a measured frame of some variant
  std::vector<BestFitMiss> examples;
  double share() const { return scenes > 0 ? static_cast<double>(agree) / scenes : 0.0; }
};

// The subsystem alone `auto` in a car scene at 60 FPS: 320x180 and 640x360, 1 to 16
// dynamic lights (for shadows also as many static ones, where octree_sse is a candidate),
// casters at 10, 45 and 80 world units, and for physics 1 to 200 objects, for particles 0
// to 9000 particles.
std::vector<scene::SceneSpec> best_fit_grid(scene::Subsystem subsystem);

// Scenes none of which is in best_fit_grid, to judge a knowledge base tuned on that grid:
// 480x270 (between its resolutions) and 960x540 (beyond them), 3, 5, 7, 10 and 14 lights,
// the car and the tiger, casters at 25 and 60, budgets of 30 and 60 FPS; for shadows the
// lights all dynamic or all static, for physics 50, 100 and 150 objects, for particles
// 3000 and 6000 particles.
std::vector<scene::SceneSpec> held_out_grid(scene::Subsystem subsystem);

// The best quality that meets the budget: the highest-ranked of `variants` (lowest first)
// whose frame (measured where `measured` has it, else predicted) is within the budget,
// else the lowest. `from_measurement` says whether a measured frame went into it.
std::string best_fit_variant(const model::ModelsFile& models, const MeasuredFrames* measured,
                             const scene::SceneSpec& spec, scene::Subsystem subsystem,
                             const std::vector<std::string>& variants, bool* from_measurement = nullptr);

BestFitAgreement best_fit_agreement(const std::string& kb_dir, const model::ModelsFile& models,
                                    const std::string& models_file, scene::Subsystem subsystem,
                                    const std::vector<scene::SceneSpec>& grid, int examples = 3,
                                    const MeasuredFrames* measured = nullptr);

}  // namespace frameplan::validate
