#include "frameplan/model/fit.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace frameplan::model {
namespace {

// One row's residual, linear in the (scaled) coefficients: (z . theta - y) / s.
class RowCost final : public ceres::CostFunction {
 public:
  RowCost(std::vector<double> z, double y, double s) : z_(std::move(z)), y_(y), s_(s) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(z_.size()));
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    double prediction = 0;
    for (std::size_t j = 0; j < z_.size(); ++j) prediction += z_[j] * parameters[0][j];
    residuals[0] = (prediction - y_) / s_;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      for (std::size_t j = 0; j < z_.size(); ++j) jacobians[0][j] = z_[j] / s_;
    }
    return true;
  }

 private:
  std::vector<double> z_;
  double y_, s_;
};

ceres::LossFunction* make_loss(const FitOptions& o) {
  switch (o.loss) {
    case FitOptions::Loss::kHuber:
      return new ceres::HuberLoss(o.loss_scale);
    case FitOptions::Loss::kCauchy:
      return new ceres::CauchyLoss(o.loss_scale);
    case FitOptions::Loss::kSquared:
      return nullptr;
  }
  return nullptr;
}

std::string plural(int n, const char* what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

}  // namespace

std::string FitOptions::validate() const {
  if (!(loss_scale > 0) || !std::isfinite(loss_scale)) return "loss_scale must be positive";
  if (!(relative_floor > 0) || relative_floor >= 1) return "relative_floor must be in (0, 1)";
  if (!(rank_tolerance > 0) || rank_tolerance >= 1) return "rank_tolerance must be in (0, 1)";
  if (max_iterations < 1) return "max_iterations must be at least 1";
  return "";
}

std::string FitResult::brief() const {
  std::ostringstream os;
  os << (status == Status::kOk        ? "ok"
         : status == Status::kReduced ? "reduced"
                                      : "refused")
     << ": " << terms.size() << " terms, " << rows_used << " rows, dof " << degrees_of_freedom
     << ", scale " << residual_scale;
  for (const std::string& n : notes) os << "; " << n;
  return os.str();
}

FitResult fit(const ModelForm& form, std::span<const Observation> rows, const FitOptions& options) {
  FitResult result;
  result.relative_floor = options.relative_floor;
  if (const std::string problem = options.validate(); !problem.empty()) {
    result.notes.push_back("refused: bad options: " + problem);
    return result;
  }
  if (form.terms.empty()) {
    result.notes.push_back("refused: the form has no basis terms");
    return result;
  }

  // 1. Usable rows.
  std::vector<const Observation*> used;
  int non_finite = 0, non_positive = 0;
  for (const Observation& r : rows) {
    bool finite = std::isfinite(r.frame_ms) && std::isfinite(r.sigma_ms) && r.sigma_ms >= 0 &&
                  std::isfinite(r.offset_ms) && r.offset_ms >= 0;
    for (double f : r.features) finite = finite && std::isfinite(f) && f >= 0;
    if (!finite) {
      ++non_finite;
    } else if (r.frame_ms <= 0) {
      ++non_positive;
    } else {
      used.push_back(&r);
    }
  }
  if (non_finite > 0) {
    result.notes.push_back(plural(non_finite, "row") +
                           " with NaN, infinite or negative values dropped");
  }
  if (non_positive > 0) {
    result.notes.push_back(plural(non_positive, "row") + " with zero or negative time dropped");
  }
  const int n = static_cast<int>(used.size());
  if (n == 0) {
    result.notes.push_back("refused: no usable rows");
    return result;
  }

  // 2. Scaled, weighted design matrix.
  const int p_all = static_cast<int>(form.terms.size());
  Eigen::MatrixXd x(n, p_all);
  Eigen::VectorXd y(n), s(n);  // y: what the terms must explain (the frame less its offset)
  for (int i = 0; i < n; ++i) {
    const Observation& r = *used[i];
    for (int j = 0; j < p_all; ++j) x(i, j) = form.terms[j].evaluate(r);
    y(i) = r.frame_ms - r.offset_ms;
    const double floor = options.relative_floor * r.frame_ms;
    s(i) = std::sqrt(r.sigma_ms * r.sigma_ms + floor * floor);
  }
  // Each term's range over the rows: how far a prediction reaches beyond them
  // (extrapolation_doublings).
  std::vector<double> col_min(p_all), col_max(p_all);
  for (int j = 0; j < p_all; ++j) {
    col_min[j] = x.col(j).minCoeff();
    col_max[j] = x.col(j).maxCoeff();
  }
  std::vector<int> candidates;
  std::vector<double> column_scale(p_all, 1);
  for (int j = 0; j < p_all; ++j) {
    const double m = x.col(j).cwiseAbs().maxCoeff();
    if (!(m > 0) || !std::isfinite(m)) {
      result.notes.push_back("term '" + form.terms[j].name + "' dropped: zero on every row");
      continue;
    }
    column_scale[j] = m;
    candidates.push_back(j);
  }
  if (candidates.empty()) {
    result.notes.push_back("refused: every basis term is zero on the data");
    return result;
  }
  Eigen::MatrixXd zw(n, static_cast<int>(candidates.size()));
  for (int c = 0; c < static_cast<int>(candidates.size()); ++c) {
    const int j = candidates[c];
    zw.col(c) = (x.col(j) / column_scale[j]).cwiseQuotient(s);
  }

  // 3. Rank: drop terms the data cannot tell apart (collinear, constant beside a
  // constant, more terms than rows).
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(zw);
  qr.setThreshold(options.rank_tolerance);
  const int rank = static_cast<int>(qr.rank());
  std::vector<int> kept_cols;
  for (int k = 0; k < rank; ++k) kept_cols.push_back(qr.colsPermutation().indices()(k));
  std::sort(kept_cols.begin(), kept_cols.end());
  for (int c = 0; c < static_cast<int>(candidates.size()); ++c) {
    if (!std::binary_search(kept_cols.begin(), kept_cols.end(), c)) {
      result.notes.push_back("term '" + form.terms[candidates[c]].name + "' dropped: " +
                             (n < static_cast<int>(candidates.size())
                                  ? "fewer rows (" + std::to_string(n) + ") than terms"
                                  : std::string("linearly dependent on the other terms")));
    }
  }
  const int p = static_cast<int>(kept_cols.size());
  Eigen::MatrixXd a(n, p);
  for (int k = 0; k < p; ++k) a.col(k) = zw.col(kept_cols[k]);
  const Eigen::VectorXd b = y.cwiseQuotient(s);

  // 4. Start from the clipped least-squares solution, then Ceres with theta >= 0.
  Eigen::VectorXd start = a.colPivHouseholderQr().solve(b);
  for (int k = 0; k < p; ++k) {
    if (!std::isfinite(start(k)) || start(k) < 0) start(k) = 0;
  }
  if (start.maxCoeff() <= 0) {
    // b can be negative where the offset alone overshoots the frame: start at the bound.
    start.setConstant(std::max(b.mean(), 0.0) / std::max(1.0, a.mean() * p));
  }
  std::vector<double> theta(start.data(), start.data() + p);
  {
    ceres::Problem::Options po;
    ceres::Problem problem(po);
    ceres::LossFunction* loss = make_loss(options);
    for (int i = 0; i < n; ++i) {
      std::vector<double> z(p);
      for (int k = 0; k < p; ++k) z[k] = a(i, k) * s(i);  // undo the weight: RowCost divides
      problem.AddResidualBlock(new RowCost(std::move(z), y(i), s(i)), loss, theta.data());
    }
    for (int k = 0; k < p; ++k) problem.SetParameterLowerBound(theta.data(), k, 0.0);
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = options.max_iterations;
    so.function_tolerance = 1e-14;
    so.gradient_tolerance = 1e-14;
    so.parameter_tolerance = 1e-14;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    bool finite = summary.IsSolutionUsable();
    for (double t : theta) finite = finite && std::isfinite(t);
    if (!finite) {
      for (int k = 0; k < p; ++k) theta[k] = start(k);
      result.notes.push_back("the solver did not converge (" + summary.message +
                             "); clipped least squares used");
    }
  }

  // 5. Residual scale and covariance over the coefficients not held at zero.
  double rss = 0;
  for (int i = 0; i < n; ++i) {
    double pred = 0;
    for (int k = 0; k < p; ++k) pred += a(i, k) * theta[k];
    rss += (pred - b(i)) * (pred - b(i));
  }
  std::vector<int> active;
  for (int k = 0; k < p; ++k) {
    if (theta[k] > 1e-12 * std::max(1.0, *std::max_element(theta.begin(), theta.end()))) {
      active.push_back(k);
    }
  }
  const int dof = n - static_cast<int>(active.size());
  result.degrees_of_freedom = std::max(dof, 0);
  result.residual_scale = dof > 0 ? std::sqrt(rss / dof) : 1.0;
  if (dof <= 0) {
    result.notes.push_back("no degrees of freedom left: intervals rest on the " +
                           std::to_string(options.relative_floor * 100) + "% noise floor alone");
  }
  Eigen::MatrixXd cov_scaled = Eigen::MatrixXd::Zero(p, p);
  if (!active.empty()) {
    std::vector<double> theta_active;
    for (int k : active) theta_active.push_back(theta[k]);
    ceres::Problem problem;
    for (int i = 0; i < n; ++i) {
      std::vector<double> z;
      for (int k : active) z.push_back(a(i, k) * s(i));
      problem.AddResidualBlock(new RowCost(std::move(z), y(i), s(i)), nullptr, theta_active.data());
    }
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.null_space_rank = -1;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> blocks = {
        {theta_active.data(), theta_active.data()}};
    const int q = static_cast<int>(active.size());
    std::vector<double> c(static_cast<std::size_t>(q) * q, 0.0);
    if (covariance.Compute(blocks, &problem) &&
        covariance.GetCovarianceBlock(theta_active.data(), theta_active.data(), c.data())) {
      const double scale2 = result.residual_scale * result.residual_scale;
      for (int u = 0; u < q; ++u) {
        for (int v = 0; v < q; ++v) {
          cov_scaled(active[u], active[v]) = c[static_cast<std::size_t>(u) * q + v] * scale2;
        }
      }
    } else {
      result.notes.push_back("covariance unavailable (rank-deficient at the solution)");
    }
  }

  // 6. Back to the terms' own units.
  result.terms.clear();
  result.theta.assign(p, 0);
  result.covariance.assign(static_cast<std::size_t>(p) * p, 0);
  result.term_min.assign(p, 0);
  result.term_max.assign(p, 0);
  for (int k = 0; k < p; ++k) {
    const int j = candidates[kept_cols[k]];
    result.terms.push_back(form.terms[j]);
    result.theta[k] = theta[k] / column_scale[j];
    result.term_min[k] = col_min[j];
    result.term_max[k] = col_max[j];
  }
  for (int u = 0; u < p; ++u) {
    for (int v = 0; v < p; ++v) {
      const double su = column_scale[candidates[kept_cols[u]]];
      const double sv = column_scale[candidates[kept_cols[v]]];
      const double value = cov_scaled(u, v) / (su * sv);
      result.covariance[static_cast<std::size_t>(u) * p + v] = std::isfinite(value) ? value : 0;
    }
  }
  result.rows_used = n;
  result.status = p < p_all ? FitResult::Status::kReduced : FitResult::Status::kOk;
  return result;
}

FitResult without_terms(const FitResult& model, std::span<const std::string> names) {
  if (names.empty()) return model;
  const std::size_t p = model.terms.size();
  std::vector<std::size_t> kept;
  for (std::size_t k = 0; k < p; ++k) {
    if (std::find(names.begin(), names.end(), model.terms[k].name) == names.end()) kept.push_back(k);
  }
  if (kept.size() == p) return model;
  FitResult out = model;
  out.terms.clear();
  out.theta.clear();
  out.term_min.clear();
  out.term_max.clear();
  out.covariance.assign(kept.size() * kept.size(), 0.0);
  const bool ranges = model.term_min.size() == p && model.term_max.size() == p;
  for (std::size_t u = 0; u < kept.size(); ++u) {
    out.terms.push_back(model.terms[kept[u]]);
    out.theta.push_back(model.theta[kept[u]]);
    if (ranges) {
      out.term_min.push_back(model.term_min[kept[u]]);
      out.term_max.push_back(model.term_max[kept[u]]);
    }
    for (std::size_t v = 0; v < kept.size(); ++v) {
      out.covariance[u * kept.size() + v] =
          model.covariance.size() == p * p ? model.covariance[kept[u] * p + kept[v]] : 0.0;
    }
  }
  return out;
}

double extrapolation_doublings(const FitResult& model, const Observation& x) {
  const std::size_t p = model.terms.size();
  if (!model.usable() || model.term_min.size() != p || model.term_max.size() != p) return 0;
  double out = 0;
  for (std::size_t k = 0; k < p; ++k) {
    if (!(model.theta[k] > 0)) continue;  // a term that costs nothing moves nothing
    const double v = model.terms[k].evaluate(x);
    const double lo = model.term_min[k], hi = model.term_max[k];
    if (!std::isfinite(v) || !(hi > 0)) continue;
    if (v > hi) out = std::max(out, std::log2(v / hi));
    if (lo > 0 && v > 0 && v < lo) out = std::max(out, std::log2(lo / v));
  }
  return out;
}

Prediction predict(const FitResult& model, const Observation& x, double level) {
  Prediction out;
  out.level = level;
  if (!model.usable()) return out;
  const std::size_t p = model.terms.size();
  std::vector<double> basis(p);
  double mean = 0;
  for (std::size_t k = 0; k < p; ++k) {
    basis[k] = model.terms[k].evaluate(x);
    mean += model.theta[k] * basis[k];
  }
  double variance = 0;
  for (std::size_t u = 0; u < p; ++u) {
    for (std::size_t v = 0; v < p; ++v) {
      variance += basis[u] * model.covariance[u * p + v] * basis[v];
    }
  }
  const double whole = mean + (std::isfinite(x.offset_ms) ? std::max(x.offset_ms, 0.0) : 0.0);
  const double noise = model.residual_scale * model.relative_floor * whole;
  variance = std::max(variance, 0.0) + noise * noise;
  const double scale =
      std::isfinite(model.interval_scale) && model.interval_scale >= 0 ? model.interval_scale : 1.0;
  const double half =
      scale * student_t_quantile(level, model.degrees_of_freedom) * std::sqrt(variance);
  out.frame_ms = std::isfinite(mean) ? std::max(mean, 0.0) : 0.0;
  out.low_ms = std::max(out.frame_ms - half, 0.0);
  out.high_ms = std::isfinite(half) ? out.frame_ms + half : out.frame_ms;
  return out;
}

}  // namespace frameplan::model
