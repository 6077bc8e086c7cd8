// Choosing a model form by grouped cross-validation.
//
// Rows are held out a whole group at a time (a light count, a mesh: Observation::group),
// never row by row, because a cost model is used to predict configurations it has not
// seen, and neighbouring rows of one configuration share most of their error. Each group
// is predicted by a fit to all the others; the errors and interval coverage of those
// predictions are what a form is judged by.
#pragma once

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
  double coverage90 = 0;               // share of held-out rows inside their 90% interval
  std::vector<double> abs_rel_errors;  // one per held-out row, in row order of use
  std::vector<std::size_t> row_index;  // the row (into the input) of each error
  std::vector<bool> inside90;          // whether that row fell inside its interval
};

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
CvResult cross_validate_on_base(const ModelForm& form, std::span<const Observation> rows,
                                const ModelForm& base_form, std::span<const Observation> base_rows,
                                const FitOptions& options = {});

struct FormChoice {
  int index = -1;                 // into the candidates; -1 when none could be fitted
  std::vector<CvResult> results;  // one per candidate
};

// The candidate with the lowest median held-out error (ties: fewer terms, then the
// earlier candidate).
FormChoice choose_form(std::span<const ModelForm> candidates, std::span<const Observation> rows,
                       const FitOptions& options = {});

}  // namespace frameplan::model
