// A models file: one fitted cost model per variant, with where its data came from and how
// well it predicts configurations it did not see (MODELS.json, `frameplan fit`).
//
// fit_models() turns the performance database's summaries into models. The base frame
// (frame.base) is fitted first. Every other variant's row is a whole frame (base + the
// variant); its model is the increment over the fitted base, fitted with the base's
// prediction as each row's offset so its errors are weighed against the whole measured
// frame. Candidate forms (model_forms.h) are compared by cross-validation holding out
// whole light counts and, separately, whole meshes; a variant's folds refit the base
// without the held-out group too, so the held-out errors are those of the composed frame
// (base + increment), the figure the accuracy targets are stated for. The winner is the
// form with the smallest distance to the targets (max of median / 5% and p95 / 15%,
// averaged over the two hold-outs), fitted on every row.
//
// Intervals: each model's interval_scale is calibrated on the held-out scores of its
// chosen form, pooled over both hold-outs (an increment's with the base's calibrated
// half-width beside it), and the stored coverage90 is nested: each held-out group judged
// by the scale the rows outside it give (cross_validation.h). coverage90_raw is the
// covariance interval's, for comparison.
//
// Beside each model: the noise floor of its own rows (a model cannot predict a row more
// closely than the row repeats), and, per subsystem, the held-out errors pooled over its
// variants.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "frameplan/measure/perf_db.h"
#include "frameplan/model/cross_validation.h"
#include "frameplan/model/fit.h"

namespace frameplan::model {

// How closely the rows themselves repeat.
struct NoiseFloor {
  int rows = 0;
  int noisy_rows = 0;         // flagged by the sweep: 95% interval of the median wider than 5%
  double spread_median = 0;   // median over rows of MAD / median (frame-to-frame spread)
  double ci_half_median = 0;  // median over rows of the median's 95% half-width / median
  // Pairs of rows that measure the same work twice: frame.base with static and with
  // dynamic lights at equal features (the base frame draws both kinds alike). The
  // per-row repeatability is |a - b| / mean(a, b) / sqrt(2).
  int twin_pairs = 0;
  double twin_median = 0;
  double twin_p95 = 0;
  // Configurations measured in more than one run (scripts/measure_reference.sh measures
  // the reference twice, minutes apart): the fit keeps each one's fastest median, and
  // these are the runs' disagreement, (slowest - fastest) / fastest, over them.
  int repeated = 0;
  double repeat_median = 0;
  double repeat_p95 = 0;
  // Rows measured with `bench --pin-fastest` (their features say the CPU chosen,
  // measure/host_probe.h): drawn on the CPU whose host probe was fastest.
  int pinned_rows = 0;
};

// Held-out accuracy pooled over several models' rows (a subsystem's variants).
struct HeldOut {
  int predictions = 0;
  double median_abs_rel_error = 0;
  double p95_abs_rel_error = 0;
  double coverage90 = 0;      // calibrated intervals, nested (cross_validation.h)
  double coverage90_raw = 0;  // the covariance intervals alone
  // The same over the rows the sweep did not flag noisy: how much the flagged rows cost.
  int clean_predictions = 0;
  double clean_median_abs_rel_error = 0;
  double clean_p95_abs_rel_error = 0;
};

// One held-out prediction of a model's chosen form: in memory only (fit_models fills it,
// the models file does not store it; `frameplan fit --residuals` writes them as CSV), to
// see which configurations a form misses and in which direction.
struct HeldOutRow {
  std::string hold_out;  // "lights", "mesh", "objects" or "particles"
  std::string group;     // the group held out: "lights=4", "mesh=599", ...
  std::string config_key;
  double measured_ms = 0;
  double predicted_ms = 0;  // by the fit without the row's group (composed for an increment)
  double base_ms = 0;       // of which the base frame's part (0 for a whole-frame model)
  bool inside90 = false;    // inside its calibrated 90% interval (nested)
};

struct VariantModel {
  std::string variant;
  std::string form;  // the chosen candidate's name
  std::string rationale;
  FitResult fit;
  CvResult cv_lights;  // held out by light count
  CvResult cv_meshes;  // held out by mesh
  int candidates = 0;
  // Every candidate form tried, one line each: its held-out errors and its distance to the
  // targets (the mean over the hold-outs of the worse of median / 5% and p95 / 15%), the
  // one chosen marked "(chosen)": why this form and not another. An increment's forms are
  // tried over the whole base and, where both shade every light per pixel, over the base
  // without its light passes (replaces_base). Empty in files written before.
  std::vector<std::string> forms_tried;
  // true: the model is an increment over frame.base and cv_* are errors of the composed
  // frame (base + increment); false: a whole-frame model (frame.base itself).
  bool on_base = false;
  // Base terms whose work this variant's own passes do instead (on_base only): its
  // increment is over the base without them, and a frame with it has its base part
  // without them. The groupings draw the lights with programs of their own: illumination
  // low's Lambert-only light passes cost less per lit pixel than the base's, which no
  // non-negative increment over the whole base can say. Chosen by cross-validation.
  std::vector<std::string> replaces_base;
  NoiseFloor noise;
  std::vector<std::string> worst;  // the worst held-out rows, described, worst first
  // Each group's own held-out errors, one line per hold-out: "by mesh: tiger (599 faces)
  // <median>% / <p95>% (<n> rows), car ...": which light count or mesh the pooled p95 comes
  // from.
  std::vector<std::string> by_group;
  std::vector<HeldOutRow> held_out;  // every held-out row of cv_lights and cv_meshes
};

struct SubsystemAccuracy {
  std::string subsystem;  // "frame" (the base frame), "shadows", ...
  std::vector<std::string> variants;
  HeldOut lights, meshes;
  NoiseFloor noise;  // over the subsystem's rows (twins: frame only)
  std::vector<std::string> by_group;  // VariantModel::by_group, pooled over the variants
};

struct ModelsFile {
  std::string machine_key;
  std::string machine;  // human description (CPU, cores, renderer, llvmpipe threads)
  // The rows' CPU (/proc/cpuinfo's model name) and cores: costs are this machine's, and a
  // machine of the same kind may have another CPU, whose costs can differ by far more than
  // a model's error (data/perf/84017e46351272e3/README.md; page faults: measure/heap.h).
  // "" and 0 in files written before they were recorded.
  std::string cpu_model;
  int cores = 0;
  // The rows' LP_NUM_THREADS ("" when it was unset: llvmpipe's default, one thread per
  // core) and CPU pinning: how GL ran when they were measured, so that real runs compared
  // with these models can run the same way (cli/llvmpipe_env.h).
  std::string lp_num_threads;
  std::string core_pinning;
  // What the C library did with freed memory when the rows were measured ("" for glibc's
  // default, "resident": measure/heap.h): validate and report render their real runs so.
  // "" in files written before it was recorded.
  std::string heap;
  std::string source;   // database path or dataset name
  int source_rows = 0;
  // A calibrated file (calibrate.h): the models file it was adapted from, and one line per
  // calibration row (its configuration, measured and predicted before and after) and how
  // the adaptation was made. Empty for a file fitted from its own rows.
  std::string calibrated_from;
  std::vector<std::string> calibration;
  std::string created_at;
  std::string git_revision;
  std::map<std::string, VariantModel> variants;  // by "subsystem.variant" and "frame.base"
  std::map<std::string, SubsystemAccuracy> subsystems;
  // How a frame's parts combine on this machine (composition.h) and the evidence.
  std::string composition = "sum";
  std::string composition_evidence;
};

// Uses summaries with metric "frame_ms", leaving out the rows measured at a map size of
// their own (measure::swept_map_size). Throws std::invalid_argument when the rows hold
// no frame.base measurement or come from more than one machine without `machine_key`
// choosing one.
ModelsFile fit_models(const std::vector<measure::FlatSummary>& rows, const std::string& source,
                      const std::string& machine_key = "", const FitOptions& options = {});

// JSON, written to a temporary file and renamed (nothing half-written).
void write_models_file(const ModelsFile& models, const std::string& path);
// Throws std::invalid_argument naming the file and JSON path.
ModelsFile read_models_file(const std::string& path);

// What differs between the machine `models` were fitted on and `here` that changes what a
// frame costs: the CPU model and the core count (LP_NUM_THREADS and pinning, which real
// runs can match, are cli/llvmpipe_env.h's). One sentence per difference; none when the
// file does not record them.
std::vector<std::string> machine_differences(const ModelsFile& models,
                                             const measure::MachineInfo& here);

// Records the machine the rows were measured on: CPU, cores, LP_NUM_THREADS, pinning and
// heap, and `machine`, their one-line description ("CPU, N cores, renderer, ...").
void record_machine(ModelsFile& models, const measure::MachineInfo& machine);

// The observation a configuration's features make (frame_ms and sigma left 0), for the
// variant it measured (work_features.h).
Observation observation_of(const measure::ConfigurationRow& c);

}  // namespace frameplan::model
