#include "frameplan/model/calibrate.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "frameplan/model/composition.h"
#include "frameplan/model/cross_validation.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::model {
namespace {

// The least relative scatter a row is given (Contributions::row_sd).
constexpr double kMinRowSd = 0.02;

bool drawn(const std::string& variant) {
  return variant.rfind("physics.", 0) != 0 && variant.rfind("particles.", 0) != 0 &&
         variant.rfind("fuzzy.", 0) != 0;
}

struct RowResidual {
  RowResidual(std::vector<double> c, double y, double sd, int groups)
      : c_(std::move(c)), y_(y), sd_(sd), groups_(groups) {}
  template <typename T>
  bool operator()(T const* const* p, T* r) const {
    T sum = T(0);
    for (int g = 0; g < groups_; ++g) sum += exp(p[0][g + 1]) * c_[static_cast<std::size_t>(g)];
    r[0] = (sum - T(y_)) / T(y_ * sd_);
    return true;
  }
  std::vector<double> c_;
  double y_, sd_;
  int groups_;
};

struct PriorResidual {
  PriorResidual(int g, double sd) : g_(g), sd_(sd) {}
  template <typename T>
  bool operator()(T const* const* p, T* r) const {
    r[0] = (p[0][g_ + 1] - p[0][0]) / T(sd_);
    return true;
  }
  int g_;
  double sd_;
};

double quantile_of(std::vector<double> v, double q) { return v.empty() ? 0.0 : quantile(std::move(v), q); }

}  // namespace

std::vector<CalibrationRow> calibration_rows(const std::vector<measure::FlatSummary>& rows, bool keep_noisy) {
  std::map<std::string, std::size_t> at;  // config key -> index in out
  std::vector<CalibrationRow> out;
  for (const measure::FlatSummary& f : rows) {
    if (f.summary.metric != "frame_ms" || (f.summary.noisy && !keep_noisy) || !(f.summary.stats.median > 0)) continue;
    if (!drawn(f.configuration.variant) || measure::swept_map_size(f.configuration)) continue;
    nlohmann::json features = nlohmann::json::parse(f.configuration.features_json, nullptr, false);
    if (features.is_discarded() || !features.contains("spec")) continue;
    scene::SceneSpec spec;
    try {
      spec = scene::parse_scene(features.at("spec").dump(), f.configuration.config_key);
    } catch (const std::invalid_argument&) {
      continue;  // a spec this build no longer reads
    }
    const double ms = f.summary.stats.median;
    if (auto it = at.find(f.configuration.config_key); it != at.end()) {
      out[it->second].measured_ms = std::min(out[it->second].measured_ms, ms);
      continue;
    }
    at[f.configuration.config_key] = out.size();
    out.push_back({f.configuration.config_key, f.configuration.variant, spec, ms});
  }
  return out;
}

Contributions contributions(const ModelsFile& models, const std::vector<CalibrationRow>& rows) {
  Contributions c;
  std::set<std::string> names;
  for (const auto& [v, m] : models.variants) {
    for (const BasisTerm& t : m.fit.terms) names.insert(t.name);
  }
  c.groups.assign(names.begin(), names.end());
  // One copy of the models per group, every other group's coefficients zero: the frame is
  // linear in the coefficients, so its prediction is that group's contribution.
  std::vector<ModelsFile> only;
  for (const std::string& g : c.groups) {
    ModelsFile m = models;
    for (auto& [v, vm] : m.variants) {
      for (std::size_t t = 0; t < vm.fit.terms.size(); ++t) {
        if (vm.fit.terms[t].name != g) vm.fit.theta[t] = 0;
      }
    }
    only.push_back(std::move(m));
  }
  for (const CalibrationRow& r : rows) {
    const FramePrediction whole = predict_frame(models, r.spec);
    std::vector<double> by(c.groups.size(), 0.0);
    const bool ok = whole.unmodelled.empty() && whole.frame_ms > 0;
    if (ok) {
      for (std::size_t g = 0; g < only.size(); ++g) by[g] = predict_frame(only[g], r.spec).frame_ms;
    }
    c.by_row.push_back(by);
    c.predicted.push_back(ok ? whole.frame_ms : 0.0);
    c.predictable.push_back(ok);
    double sd = kMinRowSd;
    if (auto v = models.variants.find(r.variant); v != models.variants.end()) {
      sd = std::max(sd, 1.4826 * v->second.cv_lights.median_abs_rel_error);
    }
    c.row_sd.push_back(sd);
  }
  return c;
}

std::vector<int> choose_design(const Contributions& c, int k, const CalibrationOptions& o) {
  const std::size_t G = c.groups.size();
  // Each row's relative sensitivities to the log scales, in units of the row scatter.
  std::vector<std::vector<double>> w(c.by_row.size(), std::vector<double>(G, 0.0));
  for (std::size_t i = 0; i < c.by_row.size(); ++i) {
    if (!c.predictable[i]) continue;
    for (std::size_t g = 0; g < G; ++g) w[i][g] = c.by_row[i][g] / (c.predicted[i] * c.row_sd[i]);
  }
  // The population the calibrated models are to predict: every predictable row, through
  // the second moment of its sensitivities. The design is I-optimal: each step adds the
  // row that most reduces the mean prediction variance over that population,
  // (M^-1 w)^T A (M^-1 w) / (1 + w^T M^-1 w), from the prior's precision.
  std::vector<double> A(G * G, 0.0);
  int population = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (!c.predictable[i]) continue;
    ++population;
    for (std::size_t a = 0; a < G; ++a) {
      if (w[i][a] == 0) continue;
      for (std::size_t b = 0; b < G; ++b) A[a * G + b] += w[i][a] * w[i][b];
    }
  }
  for (double& x : A) x /= std::max(1, population);
  std::vector<double> inv(G * G, 0.0);
  for (std::size_t g = 0; g < G; ++g) inv[g * G + g] = o.prior_sd * o.prior_sd;
  std::vector<bool> taken(c.by_row.size(), false);
  std::vector<int> out;
  std::vector<double> mw(G);
  for (int step = 0; step < k; ++step) {
    int best = -1;
    double best_gain = -1;
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (taken[i] || !c.predictable[i]) continue;
      for (std::size_t a = 0; a < G; ++a) {
        double s = 0;
        for (std::size_t b = 0; b < G; ++b) s += inv[a * G + b] * w[i][b];
        mw[a] = s;
      }
      double denom = 1, num = 0;
      for (std::size_t a = 0; a < G; ++a) denom += w[i][a] * mw[a];
      for (std::size_t a = 0; a < G; ++a) {
        if (mw[a] == 0) continue;
        double s = 0;
        for (std::size_t b = 0; b < G; ++b) s += A[a * G + b] * mw[b];
        num += mw[a] * s;
      }
      const double gain = num / denom;
      if (gain > best_gain) {
        best_gain = gain;
        best = static_cast<int>(i);
      }
    }
    if (best < 0) break;
    const auto u = static_cast<std::size_t>(best);
    taken[u] = true;
    out.push_back(best);
    // Sherman-Morrison: inv -= (inv w)(inv w)^T / (1 + w^T inv w).
    for (std::size_t a = 0; a < G; ++a) {
      double s = 0;
      for (std::size_t b = 0; b < G; ++b) s += inv[a * G + b] * w[u][b];
      mw[a] = s;
    }
    double denom = 1;
    for (std::size_t a = 0; a < G; ++a) denom += w[u][a] * mw[a];
    for (std::size_t a = 0; a < G; ++a) {
      for (std::size_t b = 0; b < G; ++b) inv[a * G + b] -= mw[a] * mw[b] / denom;
    }
  }
  return out;
}

namespace {

Calibration fit_with_prior(const Contributions& c, const std::vector<double>& measured_ms,
                           const std::vector<int>& rows, double prior_sd);

}  // namespace

Calibration fit_calibration(const Contributions& c, const std::vector<double>& measured_ms,
                            const std::vector<int>& rows, const CalibrationOptions& o) {
  if (o.prior_sds.empty() || rows.size() < 4) {
    Calibration cal = fit_with_prior(c, measured_ms, rows, o.prior_sd);
    cal.prior_sd_choice = "fixed";
    return cal;
  }
  // Cross-validation over the calibration rows: up to 5 folds, each predicted by the fit
  // on the others; the prior with the smallest mean relative error wins (ties: the tighter).
  const std::size_t folds = std::min<std::size_t>(5, rows.size());
  double best_sd = o.prior_sds.front(), best_err = INFINITY;
  std::string scores;
  for (double sd : o.prior_sds) {
    double sum = 0;
    int n = 0;
    for (std::size_t f = 0; f < folds; ++f) {
      std::vector<int> train, test;
      for (std::size_t i = 0; i < rows.size(); ++i) (i % folds == f ? test : train).push_back(rows[i]);
      const Calibration cal = fit_with_prior(c, measured_ms, train, sd);
      for (int i : test) {
        const double y = measured_ms[static_cast<std::size_t>(i)];
        sum += std::abs(calibrated_ms(c, cal, i) - y) / y;
        ++n;
      }
    }
    const double err = n > 0 ? sum / n : INFINITY;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%.3g: %.1f%%", scores.empty() ? "" : ", ", sd, 100 * err);
    scores += buf;
    if (err < best_err - 1e-12) {
      best_err = err;
      best_sd = sd;
    }
  }
  Calibration cal = fit_with_prior(c, measured_ms, rows, best_sd);
  cal.prior_sd_choice = "by " + std::to_string(folds) + "-fold cross-validation over the calibration rows (mean error " +
                        scores + ")";
  return cal;
}

namespace {

Calibration fit_with_prior(const Contributions& c, const std::vector<double>& measured_ms,
                           const std::vector<int>& rows, double prior_sd) {
  CalibrationOptions o;
  o.prior_sd = prior_sd;
  const int G = static_cast<int>(c.groups.size());
  Calibration cal;
  cal.groups = c.groups;
  std::vector<double> ratios;
  for (int i : rows) {
    const auto u = static_cast<std::size_t>(i);
    if (c.predictable[u] && measured_ms[u] > 0) ratios.push_back(measured_ms[u] / c.predicted[u]);
  }
  cal.rows = static_cast<int>(ratios.size());
  if (ratios.empty()) throw std::invalid_argument("calibration: no row the models can predict");
  if (prior_sd <= 0) {
    // One scale for every kind of work: least squares on the rows' relative errors.
    double num = 0, den = 0;
    for (double r : ratios) {
      num += 1 / r;
      den += 1 / (r * r);
    }
    cal.shared_scale = num / den;
    for (const std::string& g : c.groups) cal.scales[g] = cal.shared_scale;
    double var = 0;  // of log s: the relative errors' scatter over the rows
    for (double r : ratios) var += std::pow(cal.shared_scale / r - 1, 2);
    var /= std::max<std::size_t>(1, ratios.size() - 1) * ratios.size();
    cal.log_covariance.assign(c.groups.size(), std::vector<double>(c.groups.size(), var));
    cal.prior_sd = 0;
    return cal;
  }
  const double start = std::log(quantile_of(ratios, 0.5));
  std::vector<double> p(static_cast<std::size_t>(G) + 1, start);
  ceres::Problem problem;
  for (int i : rows) {
    const auto u = static_cast<std::size_t>(i);
    if (!c.predictable[u] || !(measured_ms[u] > 0)) continue;
    auto* f = new ceres::DynamicAutoDiffCostFunction<RowResidual, 8>(new RowResidual(c.by_row[u], measured_ms[u], c.row_sd[u], G));
    f->AddParameterBlock(G + 1);
    f->SetNumResiduals(1);
    problem.AddResidualBlock(f, nullptr, p.data());
  }
  for (int g = 0; g < G; ++g) {
    auto* f = new ceres::DynamicAutoDiffCostFunction<PriorResidual, 8>(new PriorResidual(g, o.prior_sd));
    f->AddParameterBlock(G + 1);
    f->SetNumResiduals(1);
    problem.AddResidualBlock(f, nullptr, p.data());
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 100;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  cal.shared_scale = std::exp(p[0]);
  for (int g = 0; g < G; ++g) cal.scales[c.groups[static_cast<std::size_t>(g)]] = std::exp(p[static_cast<std::size_t>(g) + 1]);
  // The scales' uncertainty: Ceres' covariance at the solution; the prior's alone where it
  // cannot be had.
  cal.log_covariance.assign(static_cast<std::size_t>(G), std::vector<double>(static_cast<std::size_t>(G), 0.0));
  ceres::Covariance::Options co;
  ceres::Covariance covariance(co);
  std::vector<std::pair<const double*, const double*>> blocks = {{p.data(), p.data()}};
  std::vector<double> full(static_cast<std::size_t>((G + 1) * (G + 1)), 0.0);
  if (covariance.Compute(blocks, &problem) && covariance.GetCovarianceBlock(p.data(), p.data(), full.data())) {
    for (int a = 0; a < G; ++a) {
      for (int b = 0; b < G; ++b) {
        cal.log_covariance[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] =
            full[static_cast<std::size_t>((a + 1) * (G + 1) + (b + 1))];
      }
    }
  } else {
    for (int g = 0; g < G; ++g) {
      cal.log_covariance[static_cast<std::size_t>(g)][static_cast<std::size_t>(g)] = o.prior_sd * o.prior_sd;
    }
  }
  cal.prior_sd = prior_sd;
  return cal;
}

}  // namespace

double calibrated_ms(const Contributions& c, const Calibration& cal, int row) {
  const auto u = static_cast<std::size_t>(row);
  double sum = 0;
  for (std::size_t g = 0; g < c.groups.size(); ++g) sum += cal.scales.at(c.groups[g]) * c.by_row[u][g];
  return sum;
}

ModelsFile apply_calibration(const ModelsFile& source, const Calibration& cal, const std::string& description) {
  ModelsFile out = source;
  std::map<std::string, std::size_t> index;
  for (std::size_t g = 0; g < cal.groups.size(); ++g) index[cal.groups[g]] = g;
  for (auto& [v, m] : out.variants) {
    FitResult& f = m.fit;
    const std::size_t n = f.terms.size();
    std::vector<double> s(n, 1.0), theta = f.theta;
    std::vector<std::size_t> gi(n, 0);
    std::vector<bool> known(n, false);
    for (std::size_t t = 0; t < n; ++t) {
      const auto it = index.find(f.terms[t].name);
      if (it == index.end()) continue;
      known[t] = true;
      gi[t] = it->second;
      s[t] = cal.scales.at(f.terms[t].name);
    }
    for (std::size_t t = 0; t < n; ++t) f.theta[t] = theta[t] * s[t];
    if (f.covariance.size() == n * n) {
      for (std::size_t a = 0; a < n; ++a) {
        for (std::size_t b = 0; b < n; ++b) {
          double cov = f.covariance[a * n + b] * s[a] * s[b];
          if (known[a] && known[b]) cov += theta[a] * theta[b] * s[a] * s[b] * cal.log_covariance[gi[a]][gi[b]];
          f.covariance[a * n + b] = cov;
        }
      }
    }
  }
  out.source = description;
  return out;
}

std::vector<TransferPoint> evaluate_transfer(const ModelsFile& source,
                                             const std::vector<measure::FlatSummary>& target_rows,
                                             const std::vector<int>& ks, bool with_fresh_fit,
                                             const CalibrationOptions& options) {
  const std::vector<CalibrationRow> rows = calibration_rows(target_rows);
  const Contributions c = contributions(source, rows);
  std::vector<double> measured;
  for (const CalibrationRow& r : rows) measured.push_back(r.measured_ms);
  // The fastest summary of each configuration, for the fresh fit.
  std::map<std::string, const measure::FlatSummary*> summary_of;
  for (const measure::FlatSummary& f : target_rows) {
    if (f.summary.metric != "frame_ms") continue;
    auto& s = summary_of[f.configuration.config_key];
    if (s == nullptr || f.summary.stats.median < s->summary.stats.median) s = &f;
  }
  std::vector<TransferPoint> out;
  for (int k : ks) {
    const std::vector<int> design = choose_design(c, k, options);
    const Calibration cal = fit_calibration(c, measured, design, options);
    std::set<int> chosen(design.begin(), design.end());
    // One global scale: least squares on the relative errors of the same rows.
    const double global = fit_with_prior(c, measured, design, 0).shared_scale;
    ModelsFile fresh;
    bool have_fresh = false;
    if (with_fresh_fit) {
      std::vector<measure::FlatSummary> picked;
      for (int i : design) picked.push_back(*summary_of.at(rows[static_cast<std::size_t>(i)].config_key));
      try {
        fresh = fit_models(picked, "fresh fit on the calibration rows");
        have_fresh = true;
      } catch (const std::invalid_argument&) {
        // No frame.base among them: the fresh fit predicts nothing.
      }
    }
    std::vector<double> em, eu, eg, ef;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (!c.predictable[i] || chosen.count(static_cast<int>(i)) != 0) continue;
      const double y = measured[i];
      em.push_back(std::abs(calibrated_ms(c, cal, static_cast<int>(i)) - y) / y);
      eu.push_back(std::abs(c.predicted[i] - y) / y);
      eg.push_back(std::abs(global * c.predicted[i] - y) / y);
      if (with_fresh_fit) {
        double e = 1.0;
        if (have_fresh) {
          const FramePrediction p = predict_frame(fresh, rows[i].spec);
          if (p.unmodelled.empty() && std::isfinite(p.frame_ms)) e = std::abs(p.frame_ms - y) / y;
        }
        ef.push_back(e);
      }
    }
    TransferPoint t;
    t.k = k;
    t.predicted_rows = static_cast<int>(em.size());
    t.method_median = quantile_of(em, 0.5);
    t.method_p95 = quantile_of(em, 0.95);
    t.unchanged_median = quantile_of(eu, 0.5);
    t.unchanged_p95 = quantile_of(eu, 0.95);
    t.global_median = quantile_of(eg, 0.5);
    t.global_p95 = quantile_of(eg, 0.95);
    t.fresh_median = quantile_of(ef, 0.5);
    t.fresh_p95 = quantile_of(ef, 0.95);
    out.push_back(t);
  }
  return out;
}

}  // namespace frameplan::model
