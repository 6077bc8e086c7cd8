// Re-tuned knowledge bases (`frameplan tune`): per subsystem, one that selects the best
// quality that meets the frame budget on this machine, judged beside the thesis's.
//
// Why the thesis's facts cannot carry it: the best fit of a subsystem with more than two
// levels moves with everything that loads the frame (light count, resolution, mesh,
// budget), and the thesis's load facts say only how loaded the frame is now and whether
// the top level would overburden it. A knowledge base on light counts alone is right at
// one resolution and budget and wrong at the next. So the tuned knowledge base keeps the
// thesis's output terms and the shape of its rules ("the top level where it does not
// overburden; one level lower where the higher one overburdens", T4.4 rows 3-4, T4.9,
// T4.11) and reads, for every level above the lowest, that level's own load
// (`load_at_<term>`, decide.h): the frame with the subsystem at that level over the budget,
// from the models or a measured run.
//
// What is re-derived: each level's load threshold. The models predict a frame; whether it
// met the budget is what the performance database measured. For each level, the
// threshold on the predicted load is the one that best separates the tuning scenes whose
// measured frame met the budget from those whose did not (the budget line, 1.0, where no
// scene was measured or where the models are right). The rules form a cascade that covers
// every input (no gaps) and lowers the level as any level's load grows (monotonic); the
// rule analysis checks both on its grid.
//
// Judged on two grids of scenes: the tuning grid (best_fit_grid) and one held out of the
// tuning (held_out_grid: other light counts, resolutions, meshes, distances and budgets),
// each knowledge base deciding as `frameplan select` does.
#pragma once

#include <string>
#include <vector>

#include "frameplan/model/models_file.h"
#include "frameplan/scene/scene_spec.h"
#include "frameplan/validate/best_fit.h"
#include "frameplan/validate/rule_analysis.h"

namespace frameplan::validate {

// One level's load threshold and the evidence it rests on.
struct LevelThreshold {
  std::string term;        // the output term ("very_high", "chan_durand")
  double threshold = 1.0;  // fits below it (the predicted frame over the budget)
  int measured = 0;        // tuning scenes with a measured frame at this level
  int measured_fit = 0;    // of them, the frame met the budget
  int wrong_at_budget = 0;     // of them, misjudged by the budget line (1.0)
  int wrong_at_threshold = 0;  // of them, misjudged by `threshold`
  // Where this level is the best fit on the tuning grid: "320x180: 1-2 lights; 640x360: none".
  std::string best_fit_where;
};

struct TunedKnowledgeBase {
  std::string subsystem;
  std::string fcl;  // the file's text
  std::vector<LevelThreshold> levels;  // every level above the lowest, lowest first
};

struct TuneOptions {
  std::string thesis_kb_dir;  // the output terms come from here, and the comparison
  // How the files' comments name the sources ("" for the paths themselves): paths inside
  // the source tree read best relative to it, and keep the files the same on every checkout.
  std::string thesis_kb_label;
  const model::ModelsFile* models = nullptr;
  std::string models_file;                   // named in the files' comments
  const MeasuredFrames* measured = nullptr;  // null: the budget line for every level
  std::string measured_source;               // named in the files' comments
  std::vector<scene::Subsystem> subsystems;  // empty: all
};

std::vector<TunedKnowledgeBase> tune(const TuneOptions& options);

// Writes `<dir>/<subsystem>.fcl` for each, every file through a temporary and a rename (a
// failure leaves no half-written file); creates `dir` when missing.
void write_tuned(const std::vector<TunedKnowledgeBase>& tuned, const std::string& dir);

// Two folders of knowledge bases judged on the same grids, scenarios and rule analysis.
struct KbColumn {
  std::string label;  // "thesis", "tuned"
  std::string kb_dir;
  std::vector<RuleAnalysis> rules;
  std::vector<BestFitAgreement> grid, held_out;
  int replay_model_best_fit = -1, replay_real_best_fit = -1;  // -1: not replayed
};

struct KbComparison {
  std::vector<KbColumn> columns;  // two
  int replay_steps = 0;
  std::string models_file;
};

// The grids and the rule analysis for `subsystems` (the replay counts are the caller's).
KbColumn judge_knowledge_bases(const std::string& label, const std::string& kb_dir,
                               const model::ModelsFile& models, const std::string& models_file,
                               const MeasuredFrames* measured,
                               const std::vector<scene::Subsystem>& subsystems);

// The side-by-side table, as markdown (tune's output and the report's section).
std::string comparison_markdown(const KbComparison& comparison);

}  // namespace frameplan::validate
