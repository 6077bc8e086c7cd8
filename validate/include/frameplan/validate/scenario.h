// Transition scenarios (thesis 5.4; data/scenarios/*.json): each X-* scenario as a
// timeline of scene states, with the load facts the thesis implies for each step and the
// selection the thesis states, cited by its CLAIMS ID.
//
//   { "id": "X-SQ", "subsystem": "shading",
//     "base": { scene-spec keys shared by every step },
//     "steps": [ { "claim": "X-SQ step 1", "condition": "one light",
//                  "scene": { scene-spec keys merged over base },
//                  "thesis_facts": { "gpu_load": 0.4, ... },
//                  "expected": "very_high" }, ... ] }
#pragma once

#include <map>
#include <string>
#include <vector>

#include "frameplan/scene/scene_spec.h"

namespace frameplan::validate {

struct ScenarioStep {
  std::string claim;
  std::string condition;
  std::string expected;  // a variant id of the subsystem (without device)
  std::string note;
  scene::SceneSpec spec;
  std::map<std::string, double> thesis_facts;  // load facts; scene facts come from spec
};

struct Scenario {
  std::string id;
  std::string subsystem;
  std::string file;
  std::vector<ScenarioStep> steps;
};

// Throws scene::SpecError naming the file and JSON path (e.g. steps[2].scene.lights).
Scenario load_scenario(const std::string& path);
// Every *.json of a folder, sorted by file name.
std::vector<Scenario> load_scenarios(const std::string& dir);

}  // namespace frameplan::validate
