// One decision per `auto` subsystem of a scene, from a fact database (thesis F1, F7): the
// library call behind `frameplan select`.
//
// Each fact a knowledge base reads comes from the first source that has it:
//   1. the facts given (`--facts`), which override everything;
//   2. the scene: its spec's features (lights, caster_distance, objects, particle_count, ...);
//   3. a measured run (`--measure`), or else the models file: the load facts of the frame
//      as it would run with the current selection in place (replay.h's definitions,
//      docs/design.md decision 8):
//        gpu_load     the predicted frame time over the budget (1 / budget_fps)
//        cpu_load     its CPU-side parts (physics.cpu.*, particles.cpu.*,
//                     reflection.medium) over the budget
//        cpu_can_help cpu_load < 0.8
//        others_need_resources  gpu_load > 1
//        higher_overburdens     the frame with this subsystem at its top variant is over
//                               the budget
//        smoothness_drop        that frame is below 30 FPS (C13)
//        load_at_<term>         the frame with this subsystem at the variant <term> (one of
//                               its knowledge base's output terms) over the budget: what a
//                               re-tuned knowledge base (tune.h) reads per quality level
// The loads depend on the selection and the selection on the loads, so the decision is a
// loop over the models: every `auto` subsystem starts at its lowest variant, all are
// selected on the loads of the frame as it stands, and the frame takes the new selection,
// until nothing changes. Where the rules alternate between selections (a variant over the
// budget is left, the lighter frame brings it back), the loop stops at the repeat and
// keeps the best of the alternating selections whose frame meets the budget (else the
// lightest), and says so.
#pragma once

#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "frameplan/fuzzy/selector.h"
#include "frameplan/measure/sweep.h"
#include "frameplan/model/models_file.h"
#include "frameplan/render/platform.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::validate {

struct FactValue {
  double value = 0;
  std::string source;  // "given", "scene", "models"
  std::string detail;  // how it was derived, for the explanation ("" for given facts)
};

struct SubsystemDecision {
  std::string subsystem;
  bool fixed = false;   // the spec names the variant: no decision
  std::string variant;  // catalog id without prefix (device.level for physics, particles)
  fuzzy::SubsystemSelection selection;  // the rules' evaluation at the kept selection's loads
  // Where the loop did not settle: the variant the rules pick at the kept selection's loads
  // when it is not the kept one (the alternation), else "".
  std::string rules_pick;
  // The variant the predicted frame has in place (`variant`, or where no rule fired the one
  // the loop left there: the lowest unless an earlier round chose another).
  std::string in_frame;
  std::map<std::string, FactValue> facts;  // what its knowledge base read, with sources
};

struct Decision {
  std::vector<SubsystemDecision> subsystems;  // in the spec's order
  int evaluations = 0;  // rounds of the loop
  bool settled = true;  // false: the rules alternated (see `note`)
  std::string note;
  std::optional<double> predicted_frame_ms;  // the chosen frame's, predicted (or measured with --measure)
};

struct DecideOptions {
  std::string kb_dir;
  std::map<std::string, double> given;      // --facts
  const model::ModelsFile* models = nullptr;  // nullptr: no models source
  std::string models_file;                  // named in the facts' details and errors
  std::string models_problem;               // why there are no models, for the error
  std::string device = "cpu";               // physics and particles variants
  // Load facts from frames measured in the renderer instead of the models: each frame the
  // loop considers is rendered (drawn subsystems) and stepped (physics, particles), as
  // replay.h's measure_frame does.
  bool measure = false;
  render::PlatformKind platform = render::PlatformKind::kOsmesa;
  measure::RepetitionPolicy repetition{2, 10, 30, 0.05, 0.10};
  bool explain = false;
  int max_evaluations = 12;
  // The frame with a selection in place from a source of the caller's (the live engine,
  // live.h: the frames it is drawing, and the models scaled to them for the selections it
  // is not drawing). Set, it replaces the models and --measure; `frame_source_name` names
  // it in the facts' sources.
  struct FrameTime {
    double frame_ms = std::numeric_limits<double>::quiet_NaN();
    double cpu_ms = 0;          // its CPU-side parts
    std::string unavailable;    // why there is none ("" when there is)
  };
  std::function<FrameTime(const std::map<scene::Subsystem, std::string>& selection)> frame_source;
  std::string frame_source_name = "live";
  // Where the loop starts, per `auto` subsystem (a variant id its knowledge base selects);
  // a subsystem not named starts at its lowest.
  std::map<scene::Subsystem, std::string> start;
};

// A fact no source can give: every such fact of every subsystem in one message, with the
// sources tried. Bad input (exit status 2).
class MissingFacts : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// The variants `subsystem`'s knowledge base in `selector` can select, as catalog ids
// (`device`.level for physics and particles), lowest quality first.
std::vector<std::string> ranked_variants(const fuzzy::Selector& selector, scene::Subsystem subsystem,
                                         const std::string& device = "cpu");

// Throws MissingFacts; std::invalid_argument for a given fact no knowledge base (and no
// scene feature) has, naming the known facts; fuzzy::InputError for a bad knowledge base.
Decision decide(const scene::SceneSpec& spec, const DecideOptions& options);

}  // namespace frameplan::validate
