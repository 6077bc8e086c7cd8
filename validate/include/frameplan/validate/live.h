// The live engine (thesis chapter 5): a scene rendered and simulated frame after frame
// while the selector picks its `auto` subsystems' variants from the frames just drawn, and
// the running renderer switches to them.
//
// Every `auto` subsystem starts at its lowest variant. Every `evaluate_every` frames the
// fact database is filled from the window of frames since the last evaluation: the load
// facts of the selection in place (decide.h's definitions) from their measured median
// frame time and CPU-side time (the CPU physics and particle steps, reflection.medium's
// CPU cube map); the loads of selections not drawn (higher_overburdens, load_at_<term>)
// from the models, scaled by how far the drawn frame is from its own prediction (the
// models calibrated on the fly). Each subsystem's rules are evaluated once on those facts
// (decide with the live frames as its source, from the selection in place), and a
// hysteresis layer per subsystem (fuzzy/hysteresis.h) decides whether the new winner wins
// clearly or steadily enough to switch. Where the rules alternate (a variant over the budget
// is left, the lighter frame brings it back), a return within 3 evaluations to a variant
// whose frame was measured over the budget when last in place is held off. A selection whose
// frame fits the budget is not left for one expected over it: measured, if that selection was
// drawn before in this scene, else the upper end of its prediction interval scaled like the
// loads. Selections drawn before in this scene have their measured frames as their facts.
//
// A switch is applied before the next frame, and its cost measured as its own stall: a
// shadow variant alone swaps the technique (its setup: volumes' caster geometry, maps and
// targets allocated); any other subsystem rebuilds the renderer from the new spec (programs
// compiled, targets allocated) and the simulations (the bodies and particles start over).
// The engine does not prepare the next variant ahead: the stall is the switch's whole cost,
// on the frame it happens.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "frameplan/fuzzy/hysteresis.h"
#include "frameplan/model/models_file.h"
#include "frameplan/render/image.h"
#include "frameplan/render/platform.h"
#include "frameplan/scene/scene_spec.h"
#include "frameplan/validate/decide.h"
#include "frameplan/validate/scenario.h"

namespace frameplan::validate {

struct LiveOptions {
  std::string kb_dir;
  const model::ModelsFile* models = nullptr;  // the what-ifs; null: selections not drawn are unknown
  std::string models_file;
  render::PlatformKind platform = render::PlatformKind::kOsmesa;
  int frames = 120;
  int evaluate_every = 10;  // frames per evaluation
  fuzzy::HysteresisSettings hysteresis;
  std::string device = "cpu";  // of the physics and particles variants the rules name
  bool explain = false;
  bool keep_image = false;  // LiveRun::image: the last frame
  // "" when fine, else what is wrong.
  std::string validate() const;
};

struct LiveSwitch {
  int frame = 0;  // the first frame drawn with the new variant
  std::string subsystem, from, to;
  double stall_ms = 0;
  std::string what;  // "shadow technique swapped", "renderer and simulations rebuilt"
};

struct LiveFrame {
  int frame = 0;
  double frame_ms = 0;  // the simulations' steps and the drawn frame
  double physics_ms = 0, particles_ms = 0, cpu_ms = 0;
  double stall_ms = 0;  // a switch applied just before this frame
  std::map<std::string, std::string> selection;  // subsystem -> variant in place
  bool evaluated = false;                        // the selector ran after this frame
  std::map<std::string, double> facts;           // at an evaluation: what the rules read, "<subsystem>.<fact>"
};

struct LiveRun {
  std::vector<LiveFrame> frames;
  std::vector<LiveSwitch> switches;
  double budget_ms = 0;
  int over_budget = 0;     // frames whose time (stalls included) is over the budget
  int evaluations = 0;
  int oscillations = 0;    // a subsystem switched back to a variant it left within the last 3 evaluations
  int held_back = 0;       // returns the engine refused: to a variant measured over the budget (live.cpp)
  int held_fitting = 0;    // switches refused: from a frame within the budget to one expected over it
  double mean_settle_frames = 0;  // from a burst of switches' first to its last, plus one interval
  double median_frame_ms = 0;
  std::map<std::string, std::string> final_selection;
  Decision last_decision;  // the last evaluation's, with its facts and explanations
  std::string models_note;  // how the what-ifs were had
  render::Image image;      // the last frame, with keep_image
  double scene_change_ms = 0;  // the world rebuilt for this run's scene before its first frame
};

// An engine that keeps running over scene changes (validate --mode live: each step of a
// scenario one run): the selection in place, its hysteresis and what it measured carry
// over from one run to the next; a changed scene rebuilds the renderer first
// (LiveRun::scene_change_ms, not a switch). A run whose `auto` subsystems differ from the
// last one's starts their selection over.
class LiveEngine {
 public:
  explicit LiveEngine(const LiveOptions& options);  // throws std::invalid_argument for bad options
  ~LiveEngine();
  LiveEngine(const LiveEngine&) = delete;
  LiveEngine& operator=(const LiveEngine&) = delete;
  // options.frames frames of `spec`. Throws as run_live.
  LiveRun run(const scene::SceneSpec& spec);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One run of a fresh engine. Throws std::invalid_argument for bad options or a spec without
// `auto` subsystems (nothing to select), fuzzy::InputError for a bad knowledge base,
// MissingFacts when the rules read a fact no source gives.
LiveRun run_live(const scene::SceneSpec& spec, const LiveOptions& options);

// One step of a scenario in the live engine, judged by the variant it settled on.
struct LiveStepRun {
  std::string claim;
  bool reverse = false;
  std::string expected;  // the thesis's selection (a level), "" when it gives none
  std::string settled;   // the scenario's subsystem's variant in place after the step
  bool agrees = false;   // settled's level is the expected one
  LiveRun run;
};

struct LiveScenarioRun {
  std::string id, subsystem;
  std::vector<LiveStepRun> steps;  // forward, then in reverse
};

// validate --mode live: each scenario in one engine that runs on over its steps, forward
// then in reverse (the scenario's subsystem `auto`). Throws as run_live.
std::vector<LiveScenarioRun> run_live_scenarios(const std::vector<Scenario>& scenarios, const LiveOptions& options);

struct LiveSummary {
  int agree = 0, judged = 0;  // steps settled on the thesis's selection, of those it gives one for
  int oscillations = 0, held_back = 0, held_fitting = 0;
  int frames = 0, over_budget = 0, switches = 0;
  double median_stall_ms = 0;     // over every switch
  double mean_settle_frames = 0;  // over the steps with switches
};
LiveSummary summarize_live(const std::vector<LiveScenarioRun>& runs);
// One sentence of the summary's numbers.
std::string live_summary_line(const LiveSummary& s);

// A Markdown table, a row per step: the thesis's selection, the one the engine settled on,
// frames over the budget, switches with their stalls, oscillations and the time to settle.
std::string live_steps_markdown(const std::vector<LiveScenarioRun>& runs);

}  // namespace frameplan::validate
