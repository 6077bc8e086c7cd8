// Re-derivation: where, on this machine, one variant overtakes another as the
// light count grows, from the fitted models, beside the thesis's thresholds (8, 9 and 14
// lights for shadows, T4.2; C3-C6).
#pragma once

#include <string>
#include <vector>

#include "frameplan/model/models_file.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::validate {

struct Crossover {
  std::string slower_before;  // variant faster at fewer lights ...
  std::string faster_after;   // ... overtaken by this one
  int lights = 0;             // the first light count where `faster_after` is faster
};

struct CrossoverTable {
  std::vector<std::string> variants;          // the modelled shadow variants
  std::vector<std::vector<double>> frame_ms;  // [light - 1][variant], predicted
  std::vector<Crossover> crossovers;
};

// Shadow variants over 1..max_lights dynamic lights in `base` (its mesh and resolution).
CrossoverTable shadow_crossovers(const model::ModelsFile& models, const scene::SceneSpec& base,
                                 int max_lights = 20);

}  // namespace frameplan::validate
