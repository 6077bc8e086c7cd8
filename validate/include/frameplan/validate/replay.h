// Replaying the thesis's transition scenarios through the selector.
//
// Every step is judged three ways:
// - thesis: the step's own load facts (what the thesis implies) with the scene's facts;
//   the selection must equal the thesis's. This is the rule verification: a mismatch
//   makes `frameplan validate` exit 1.
// - model: load facts derived from the fitted cost models' predictions on this machine;
// - real: load facts derived from frames measured in the renderer on this machine.
// The last two can disagree with the thesis and still be right here: the report shows
// the selection beside the predicted and measured frame time of every alternative and
// which alternative is the best quality that meets the frame budget.
//
// Load facts from a frame time (docs/design.md decision 8): gpu_load = frame / budget;
// cpu_load = CPU-side parts / budget; cpu_can_help = cpu_load < 0.8; others_need_resources
// = gpu_load > 1; higher_overburdens = the subsystem's top variant would exceed the budget;
// smoothness_drop = it would fall below 30 FPS (C13: below 30 FPS slowdowns are noticed).
//
// Closed loop: within a step the selection changes the load and the load the next
// facts; each step runs `evaluations_per_step` evaluations through a hysteresis layer and
// counts oscillations (a selection that changes back). Besides the fuzzy layer's margin
// and streak (fuzzy/hysteresis.h), a step back up to a level left within the last
// 2 x consecutive + 2 evaluations is held off while the current level meets the budget:
// without it, a level over budget and one under it alternate every evaluation.
#pragma once

#include <limits>
#include <map>
#include <string>
#include <vector>

#include "frameplan/fuzzy/hysteresis.h"
#include "frameplan/measure/sweep.h"
#include "frameplan/model/models_file.h"
#include "frameplan/render/platform.h"
#include "frameplan/validate/scenario.h"

namespace frameplan::validate {

enum class Mode { kModel, kReal, kBoth };

struct ReplayOptions {
  Mode mode = Mode::kModel;
  std::string kb_dir;
  const model::ModelsFile* models = nullptr;  // needed for kModel and kBoth
  render::PlatformKind platform = render::PlatformKind::kOsmesa;
  measure::RepetitionPolicy real_repetition{2, 10, 30, 0.05, 0.10};
  int evaluations_per_step = 8;
  fuzzy::HysteresisSettings hysteresis;
  // Overrides each scenario's resolution for real runs (0: keep the scenario's).
  int width = 0, height = 0;
  // A second folder of knowledge bases replayed beside `kb_dir` on the same frames (the
  // thesis's beside a re-tuned one); "" for none.
  std::string compare_kb_dir;
};

// A frame of `spec` measured in the renderer: the drawn frame (the frame harness) plus one
// step of each simulated subsystem (the simulation harness), in series. cpu_side_ms: the
// steps on the CPU (physics.cpu.*, particles.cpu.*; reflection.medium's CPU cube map is
// inside the drawn frame and not told apart). Throws std::invalid_argument for what this
// build cannot render.
struct MeasuredFrame {
  double frame_ms = 0, drawn_ms = 0, simulated_ms = 0, cpu_side_ms = 0;
  int frames = 0;  // drawn frames measured
};
MeasuredFrame measure_frame(const scene::SceneSpec& spec, render::PlatformKind platform,
                            const measure::RepetitionPolicy& repetition);

struct Alternative {
  std::string variant;  // catalog id without the subsystem prefix
  double predicted_ms = std::numeric_limits<double>::quiet_NaN();
  double measured_ms = std::numeric_limits<double>::quiet_NaN();
};

struct Judgement {
  bool available = false;
  std::string selection;  // empty: no rule fired
  std::map<std::string, double> facts;
  int oscillations = 0;
  int switches = 0;
  int held_back = 0;  // steps back up to a level just left, held off (replay.cpp)
  // FPS at each evaluation of the closed loop, with the variant then in place (NaN where
  // it has no frame time): the frame-by-frame trace of Figs 5.4-5.16.
  std::vector<double> fps_trace;
  std::string best_that_fits;  // highest quality alternative within the budget
};

struct StepResult {
  std::string claim, condition, expected, note;
  bool reverse = false;
  double budget_ms = 0;
  std::string thesis_selection;
  bool thesis_match = false;
  // false: the knowledge base reads facts the thesis's step does not give (a re-tuned one's
  // load_at_<term>), so the rule verification does not apply to it.
  bool thesis_applicable = true;
  Judgement model, real;
  Judgement compare_model, compare_real;  // with ReplayOptions::compare_kb_dir
  std::vector<Alternative> alternatives;  // lowest quality first
};

// Whether a judgement selected the best quality that meets the budget (the lowest
// alternative where none does, as best_fit.h counts).
bool selects_best_fit(const Judgement& j, const std::vector<Alternative>& alternatives);

struct ScenarioResult {
  std::string id, subsystem, file;
  std::vector<StepResult> steps;  // forward, then reverse
};

struct ReplayReport {
  std::vector<ScenarioResult> scenarios;
  int steps = 0;
  int verified = 0;  // thesis facts gave the thesis's selection
  int failed = 0;
  int not_applicable = 0;  // steps whose knowledge base the thesis's facts cannot feed
  int model_agrees = 0, real_agrees = 0;  // with the thesis, where available
  int oscillations = 0;
  // Steps (forward and reverse) whose selection is the best quality that meets the budget,
  // with the models' and the measured frames; and the same for compare_kb_dir.
  int model_best_fit = 0, real_best_fit = 0;
  int compare_model_best_fit = 0, compare_real_best_fit = 0;
};

ReplayReport replay(const std::vector<Scenario>& scenarios, const ReplayOptions& options);

// Load facts from frame times (see the header comment).
std::map<std::string, double> load_facts(double frame_ms, double cpu_ms, double top_ms,
                                         double budget_ms);

}  // namespace frameplan::validate
