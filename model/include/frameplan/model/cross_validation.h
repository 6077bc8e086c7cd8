// Choosing a model form by grouped cross-validation.
//
// Rows are held out a whole group at a time (a light count, a mesh: Observation::group),
// never row by row, because a cost model is used to predict configurations it has not
// seen, and neighbouring rows of one configuration share most of their error. Each group
// is predicted by a fit to all the others; the errors and interval coverage of those
// predictions are what a form is judged by.
//
// Calibrated intervals. The covariance interval (fit.h) covers parameter uncertainty and
// the in-sample scatter, not model discrepancy: on held-out configurations it covers far
// fewer than 90%. The remedy is normalised split-conformal prediction over the groups:
// each held-out row gets a score, the factor by which its fold's interval half-width
// would have to be scaled to just contain it (for an increment over the base, the
// increment's half-width, the base's own calibrated half added in quadrature as
// predict_frame does). The shipped interval_scale is the ceil(0.9 (n + 1))-th smallest
// of the n scores pooled over every hold-out (conformal_scale). The coverage reported
// for it is nested, so no row judges an interval calibrated on itself: for each held-out
// group, the cross-validations are rerun on the rows outside it, their scores give that
// group's scale, and the group's rows are judged with it (calibrate_nested). One
// dependence is left: an increment's scores take the base's shipped scale, which the base
// frame's own rows of that group helped calibrate (other rows than the increment's).
// Scores within a group are correlated (one light count's rows err together), so the
// coverage of few groups wanders by more than the binomial spread of its rows, and with
// n scores the quantile is at least the ceil(0.9 (n + 1))/n share: with 12 rows, the
// largest score (conservative by construction). A scale of 0 means the base's calibrated
// interval alone covers the increment's held-out frames.
#pragma once

#include <functional>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "frameplan/model/fit.h"

namespace frameplan::model {

struct CvResult {
  int folds = 0;                    // groups held out
  int predictions = 0;              // held-out rows predicted
  double median_abs_rel_error = 0;  // |predicted - measured| / measured
  double p95_abs_rel_error = 0;
  // Share of held-out rows inside their 90% interval: the calibrated interval once
  // calibrate_nested() has run, until then the covariance interval (coverage90_raw).
  double coverage90 = 0;
  double coverage90_raw = 0;           // inside the uncalibrated covariance interval
  std::vector<double> abs_rel_errors;  // one per held-out row, in row order of use
  std::vector<std::size_t> row_index;  // the row (into the input) of each error
  std::vector<double> predicted_ms;    // the held-out prediction of that row's frame
  std::vector<double> base_ms;         // of which the base frame's part (0: a whole model)
  std::vector<bool> inside90;          // whether that row fell inside its interval
  std::vector<bool> inside90_raw;      // the same for the covariance interval
  // The interval_scale at which the fold's interval would just contain the row (0 when
  // the base's interval alone does; at most kMaxScore).
  std::vector<double> scores;
};

inline constexpr double kMaxScore = 1e9;

// The split-conformal quantile: the ceil(level (n + 1))-th smallest score (the largest
// when that is past n); 1 when there are none.
double conformal_scale(std::vector<double> scores, double level = 0.90);

// Judges each held-out row of `cv` by the scale calibrated without its group: `labels`
// gives the group of every row of the input cv was run on (row_index points into it),
// `rerun(group)` the pooled scores of the cross-validations the scale is calibrated from,
// rerun on the rows outside that group. Sets inside90 and coverage90.
void calibrate_nested(CvResult& cv, std::span<const std::string> labels,
                      const std::function<std::vector<double>(const std::string&)>& rerun,
                      double level = 0.90);

// The median and 95th percentile of `v` (linear interpolation between order statistics).
double quantile(std::vector<double> v, double q);

// Leave-one-group-out. With fewer than two groups there is nothing to hold out: folds 0.
CvResult cross_validate(const ModelForm& form, std::span<const Observation> rows,
                        const FitOptions& options = {});

// The same, for a variant's increment over the base frame, judged by the whole frame:
// each fold refits the base (base_form on the base_rows outside the held-out group) and
// the increment (form on the rows outside it, offset by that base), then predicts each
// held-out row's frame_ms as base + increment, the interval's halves combined in
// quadrature as predict_frame does. Groups are matched by name across the two row sets.
// The base's half-width is taken at `base_interval_scale` (its calibrated scale) for the
// scores; the raw coverage uses both covariance intervals as they are. `replaces_base`:
// base terms whose work the variant does instead (models_file.h): the base's cost without
// them is the offset and the base part.
// `base_folds`, when given, keeps the base fitted without each group, by group, filled as
// folds need them: every form of every variant tried over one base (the same base_form,
// base_rows and options) shares one.
using BaseFolds = std::map<std::string, FitResult>;
CvResult cross_validate_on_base(const ModelForm& form, std::span<const Observation> rows,
                                const ModelForm& base_form, std::span<const Observation> base_rows,
                                const FitOptions& options = {}, double base_interval_scale = 1,
                                std::span<const std::string> replaces_base = {},
                                BaseFolds* base_folds = nullptr);

struct FormChoice {
  int index = -1;                 // into the candidates; -1 when none could be fitted
  std::vector<CvResult> results;  // one per candidate
};

// How far held-out errors are from the targets (median 5%, p95 15%): the worse of the
// two ratios. Judging by the median alone would prefer a form that is good on most
// groups and wild on the rest (one straight line through a step in the cost).
double target_distance(const CvResult& r);

// The candidate with the smallest target_distance (ties: fewer terms, then the earlier
// candidate).
FormChoice choose_form(std::span<const ModelForm> candidates, std::span<const Observation> rows,
                       const FitOptions& options = {});

}  // namespace frameplan::model
