// Fitting a cost model's non-negative coefficients to measurements, with Ceres.
//
// fit() minimises sum_i rho(r_i^2) with r_i = (o_i + sum_j theta_j b_j(x_i) - y_i) / s_i
// over theta >= 0, where o_i is the row's offset_ms (the part another model predicts; 0
// for a model of the whole frame), rho is a robust loss (Huber by default) so a noisy row
// cannot drag the fit, and s_i = sqrt(sigma_i^2 + (floor * y_i)^2): the row's measured
// standard error plus a relative floor (2% by default) of the whole frame y_i, so the fit
// minimises relative error of the frame time, the measure the accuracy targets are stated
// in. Columns are scaled to unit maximum before solving, so terms ten orders of magnitude
// apart are handled alike.
//
// The fitter says what it did instead of failing quietly: rows with NaN or non-positive
// times are dropped and counted; basis terms that are zero on every row, or linearly
// dependent on the others (collinear, or constant beside a constant term), are dropped
// and named; with fewer rows than terms the rank-revealing factorisation keeps only as
// many terms as the data determine. With no usable row it refuses. It never returns a
// NaN coefficient or a negative prediction.
//
// Uncertainty: the coefficients' covariance comes from ceres::Covariance at the
// solution (coefficients held at their zero bound are treated as fixed), scaled by the
// reduced chi-square; predict() turns it into a prediction interval for a new
// measurement (parameter uncertainty plus the residual scatter). That interval knows
// nothing of model discrepancy (a form that is wrong for configurations it has not seen);
// `interval_scale` widens or narrows it to what held-out configurations need (the grouped
// cross-validation calibrates it, cross_validation.h: 1 until then).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "frameplan/model/basis.h"

namespace frameplan::model {

struct FitOptions {
  enum class Loss { kSquared, kHuber, kCauchy };
  Loss loss = Loss::kHuber;
  double loss_scale = 1.345;     // in units of s_i
  double relative_floor = 0.02;  // the 2% floor on each row's s_i
  double rank_tolerance = 1e-9;  // relative to the largest pivot of the QR factorisation
  int max_iterations = 200;
  // Says what is wrong, or "" when the options are usable.
  std::string validate() const;
};

struct FitResult {
  enum class Status { kOk, kReduced, kRefused };
  Status status = Status::kRefused;
  std::vector<BasisTerm> terms;    // the terms kept, in the form's order
  std::vector<double> theta;       // ms per unit of each kept term, >= 0
  std::vector<double> covariance;  // terms x terms, row-major
  double residual_scale = 1;       // sqrt(reduced chi-square), in units of s_i
  int rows_used = 0;
  int degrees_of_freedom = 0;
  double relative_floor = 0.02;
  // The factor on the covariance interval's half-width that makes it cover held-out
  // configurations at its level (conformal_scale(), cross_validation.h); 1: uncalibrated.
  double interval_scale = 1;
  // Each kept term's smallest and largest value over the rows fitted (terms' order); empty
  // in files written before they were recorded.
  std::vector<double> term_min, term_max;
  std::vector<std::string> notes;  // what was dropped, regularised or refused, and why

  bool usable() const { return status != Status::kRefused; }
  std::string brief() const;  // one line: status, terms, rows, notes
};

struct Prediction {
  double frame_ms = 0;
  double low_ms = 0;  // the interval's ends, clamped at 0
  double high_ms = 0;
  double level = 0.90;
};

FitResult fit(const ModelForm& form, std::span<const Observation> rows,
              const FitOptions& options = {});

// How far `x` lies beyond the rows `model` was fitted on, in doublings: over the terms
// with a positive coefficient, the largest log2 of the term's value over its largest
// fitted value (or of its smallest fitted value over the term's, below it); 0 inside every
// range, or when the ranges were not recorded.
double extrapolation_doublings(const FitResult& model, const Observation& x);

// The cost at `x` and its prediction interval at `level` (0.90 by default: the level
// whose coverage the calibration check measures; interval_scale is calibrated at 0.90).
// The residual scatter is relative to the whole frame, x.offset_ms plus the cost, as in
// the fit; the cost alone is returned.
Prediction predict(const FitResult& model, const Observation& x, double level = 0.90);

// The model with the named terms (and their rows and columns of the covariance) taken
// out: the cost of the rest of its work. Names it does not hold are ignored.
FitResult without_terms(const FitResult& model, std::span<const std::string> names);

// The two-sided Student-t quantile: P(|T| <= t) = level for `dof` degrees of freedom.
double student_t_quantile(double level, int dof);

}  // namespace frameplan::model
