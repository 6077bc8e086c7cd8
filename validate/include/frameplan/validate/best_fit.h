// How often a subsystem's knowledge base, deciding from the fact database over the models
// (decide.h), selects the best quality that meets the frame budget: the highest-ranked of
// its variants whose predicted frame is within the budget, or the lowest when none is
// (octree_sse only where every light is static: it precomputes its volumes per light).
// Measured on a grid of scenes, so that a knowledge base is judged beyond the thesis's
// replay steps (and a re-tuned one against the thesis's on the same scenes).
#pragma once

#include <string>
#include <vector>

#include "frameplan/model/models_file.h"
#include "frameplan/scene/catalog.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::validate {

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
  std::vector<BestFitMiss> examples;
  double share() const { return scenes > 0 ? static_cast<double>(agree) / scenes : 0.0; }
};

// The subsystem alone `auto` in a car scene at 60 FPS: 320x180 and 640x360, 1 to 16
// dynamic lights, casters at 10, 45 and 80 world units, and for physics 1 to 200 objects,
// for particles 0 to 9000 particles.
std::vector<scene::SceneSpec> best_fit_grid(scene::Subsystem subsystem);

BestFitAgreement best_fit_agreement(const std::string& kb_dir, const model::ModelsFile& models,
                                    const std::string& models_file, scene::Subsystem subsystem,
                                    const std::vector<scene::SceneSpec>& grid, int examples = 3);

}  // namespace frameplan::validate
