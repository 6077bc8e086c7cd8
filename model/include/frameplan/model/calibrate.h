// Moving models to another machine with a few measurements: the source machine's models as
// the prior, a few of the target's frames as the evidence.
//
// The adaptation: every basis term of every variant is work of one kind (lit pixels, edge
// pixels, faces, a constant per frame, ...), named by the term ("lights*pixels"). Another
// machine does each kind of work at its own speed relative to the source's, so each term
// name g gets one scale s_g, shared by every variant whose model has that term. A frame's
// prediction is linear in them: predicted_i = sum_g s_g c_ig, where c_ig is what the terms
// named g contribute to row i under the source models. The scales are fitted (Ceres) to
// minimise the target rows' squared relative errors, each in units of how closely the
// source predicts such a row at home (Contributions::row_sd), plus a prior that keeps each
// log s_g near one shared log s_0 with a standard deviation chosen by cross-validation
// over the calibration rows (CalibrationOptions): with few rows the machine is one
// speed-up, with more each kind of work finds its own.
//
// The design: which rows to measure. Greedy I-optimal over the scales: each step adds the
// candidate that most reduces the mean prediction variance over all the candidates (their
// relative sensitivities c_ig / predicted_i, in units of their row scatter), starting from
// the prior's precision.
//
// Intervals: each term's coefficient and covariance scale with its s_g, and the scales'
// own uncertainty (Ceres' covariance at the solution) adds theta_t theta_u Cov(s_t, s_u)
// to the coefficients' covariance (the delta method), so the adapted intervals are wider
// than the source's where the calibration is unsure.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "frameplan/measure/perf_db.h"
#include "frameplan/model/models_file.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::model {

// A drawn frame a dataset measured: its scene and its median frame time.
struct CalibrationRow {
  std::string config_key;
  std::string variant;
  scene::SceneSpec spec;
  double measured_ms = 0;
};

// The drawn-frame rows of a dataset (frame.base, shadows and quality groupings, from each
// row's recorded spec): not physics or particle steps (their rows time one step, not a
// frame), not rows measured at a map size of their own, not rows the sweep flagged noisy.
// A configuration measured more than once keeps its fastest median, as the fit does.
// With `keep_noisy`, the flagged rows too (a calibration whose every row was flagged on a
// noisy host calibrates on them rather than on nothing, and says so).
std::vector<CalibrationRow> calibration_rows(const std::vector<measure::FlatSummary>& rows, bool keep_noisy = false);

// What the terms of each name contribute to each row's predicted frame under `models`
// (ms). Rows the models cannot predict (a variant without a model) are listed in
// `unpredictable` and have no entry in `by_row`'s sums (all zeros).
struct Contributions {
  std::vector<std::string> groups;         // term names
  std::vector<std::vector<double>> by_row;  // [row][group]
  std::vector<double> predicted;           // sum over groups
  std::vector<bool> predictable;
  // How closely the source models predict such a row on their own machine: the row's
  // variant's held-out median error (by light count) times 1.4826 (a median absolute
  // error's normal standard deviation), at least 2%. Rows of a variant the source models
  // predict loosely weigh less.
  std::vector<double> row_sd;
};
Contributions contributions(const ModelsFile& models, const std::vector<CalibrationRow>& rows);

struct CalibrationOptions {
  // The prior's standard deviation of each log scale around the shared one: chosen from
  // `prior_sds` by cross-validation over the calibration rows (each fold's rows predicted
  // by a fit on the others), unless `prior_sds` is empty; then `prior_sd`.
  // 0 is one scale for every kind of work (least squares on the relative errors).
  double prior_sd = 0.15;
  std::vector<double> prior_sds = {0, 0.03, 0.07, 0.15, 0.3};
};

struct Calibration {
  double prior_sd = 0;                   // the one used
  std::string prior_sd_choice;           // how it was chosen, one line
  double shared_scale = 1;               // s_0
  std::map<std::string, double> scales;  // s_g by term name
  std::vector<std::vector<double>> log_covariance;  // of log s_g, in Contributions::groups order
  std::vector<std::string> groups;
  int rows = 0;
};

// Greedy I-optimal choice of `k` of the predictable rows (indices into the rows).
std::vector<int> choose_design(const Contributions& c, int k, const CalibrationOptions& options = {});

Calibration fit_calibration(const Contributions& c, const std::vector<double>& measured_ms,
                            const std::vector<int>& rows, const CalibrationOptions& options = {});

// The calibrated prediction of row i (sum_g s_g c_ig).
double calibrated_ms(const Contributions& c, const Calibration& cal, int row);

// The source models with each term scaled by its s_g and the intervals widened by the
// scales' uncertainty; the file records `description` as its source.
ModelsFile apply_calibration(const ModelsFile& source, const Calibration& cal, const std::string& description);

// Offline evaluation of moving `source` to the machine of `target_rows`: for each k, the
// design's k rows calibrate, and every other predictable row is predicted. Beside the
// method, three baselines on the same k rows: the source unchanged, one global scale, and
// a fresh fit (fit_models) on the k rows alone (a row it cannot predict counts as 100%).
struct TransferPoint {
  int k = 0;
  int predicted_rows = 0;
  double method_median = 0, method_p95 = 0;
  double unchanged_median = 0, unchanged_p95 = 0;
  double global_median = 0, global_p95 = 0;
  double fresh_median = 0, fresh_p95 = 0;
};
std::vector<TransferPoint> evaluate_transfer(const ModelsFile& source,
                                             const std::vector<measure::FlatSummary>& target_rows,
                                             const std::vector<int>& ks, bool with_fresh_fit = true,
                                             const CalibrationOptions& options = {});

}  // namespace frameplan::model
