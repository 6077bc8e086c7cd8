// Rule-base analysis over a dense grid of each knowledge base's input space:
// - gaps: points where no rule fires (the output has no value, so nothing is selected);
// - conflicts: points where two rules with different conclusions both fire strongly
//   (each at least `conflict_floor`) within `conflict_margin` of each other;
// - monotonicity: along an axis of more demand (lights, dynamic_lights, objects,
//   particle_count, gpu_load, cpu_load), a step up that raises the selected variant's
//   quality rank. Some are the thesis's own rules (more shadow lights switch shadow
//   mapping to Chan & Durand, T4.2); they are listed for a person to judge.
// Axes: facts with range [0, 1] (flags such as cpu_can_help) are sampled at 0 and 1; the others at
// `points_per_axis` evenly spaced points including both ends, light counts at every whole
// number (the thesis's thresholds are one light apart).
#pragma once

#include <string>
#include <vector>

namespace frameplan::validate {

struct RuleFinding {
  std::string kind;    // "gap", "conflict", "monotonicity"
  std::string where;   // the facts, "name=value ..."
  std::string detail;  // what happened
};

struct RuleAnalysis {
  std::string subsystem;
  long long points = 0;
  long long gaps = 0;
  long long conflicts = 0;
  long long monotonicity = 0;
  std::vector<RuleFinding> examples;  // up to `examples_per_kind` of each kind
};

struct RuleAnalysisOptions {
  int points_per_axis = 6;
  double conflict_floor = 0.5;
  double conflict_margin = 0.1;
  int examples_per_kind = 3;
};

std::vector<RuleAnalysis> analyze_rules(const std::string& kb_dir,
                                        const std::vector<std::string>& subsystems,
                                        const RuleAnalysisOptions& options = {});

}  // namespace frameplan::validate
