// The selector: the thesis's knowledge bases plugged into the inference shell (F1), one per
// subsystem, evaluated against one fact database.
//
// A Selector reads `<dir>/<subsystem>.fcl` (or .fll, .fis: fll.h) for each subsystem it is
// asked for; each file's
// main output variable is named after its subsystem and its terms are variant ids
// (data/knowledge/README.md). Facts are plain name -> value pairs: the scene's (lights,
// caster_distance, ...) and the load facts (gpu_load, ...), so this module still knows
// nothing of scenes or rendering. The selection is the output term with the highest
// membership at the crisp value, with the runner-up and the margin between them.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "frameplan/fuzzy/engine.h"
#include "frameplan/fuzzy/explanation.h"

namespace frameplan::fuzzy {

struct SubsystemSelection {
  std::string subsystem;
  std::string file;
  std::string variant;  // the chosen output term; empty when no rule fired
  double crisp = 0;     // nan when no rule fired
  std::string runner_up;
  double margin = 0;
  bool no_rule_fired = false;
  std::vector<std::string> clamped_facts;  // given outside their knowledge base's range
  // Every output term and its membership at the crisp value (what the choice ranks by;
  // zeros when no rule fired): the input a Hysteresis layer needs.
  std::vector<std::string> terms;
  std::vector<double> memberships;
  Explanation explanation;  // filled when asked for
};

// `<dir>/<subsystem>.fcl`, `.fll` or `.fis`, whichever exists (the .fcl name when none
// does); an InputError when two do.
std::string knowledge_base_path(const std::string& dir, const std::string& subsystem);

class Selector {
 public:
  // Throws InputError for a missing or bad file, or a file without an output named after
  // its subsystem.
  static Selector load(const std::string& dir, const std::vector<std::string>& subsystems,
                       const EngineSettings& settings = {});

  const std::vector<std::string>& subsystems() const { return names_; }
  // The facts a subsystem's knowledge base reads (its input variables), in its order.
  std::vector<std::string> facts_needed(const std::string& subsystem) const;
  // The variants a subsystem's knowledge base can select (its output terms), in its order.
  std::vector<std::string> variants(const std::string& subsystem) const;

  // Throws InputError naming the knowledge base and every fact it needs that is missing,
  // or a NaN fact; std::out_of_range for a subsystem not loaded.
  SubsystemSelection select(const std::string& subsystem,
                            const std::map<std::string, double>& facts, bool explain = false);

 private:
  struct Entry {
    std::string file;
    Engine engine;
    int output = -1;
  };
  std::vector<std::string> names_;
  std::vector<Entry> entries_;
  Entry& entry(const std::string& subsystem);
  const Entry& entry(const std::string& subsystem) const;
};

}  // namespace frameplan::fuzzy
