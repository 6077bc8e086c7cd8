#include "frameplan/model/cross_validation.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace frameplan::model {
namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * (static_cast<double>(v.size()) - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace

CvResult cross_validate(const ModelForm& form, std::span<const Observation> rows,
                        const FitOptions& options) {
  CvResult out;
  std::set<std::string> groups;
  for (const Observation& r : rows) groups.insert(r.group);
  if (groups.size() < 2) return out;
  int inside = 0;
  std::vector<Observation> train;
  train.reserve(rows.size());
  for (const std::string& g : groups) {
    train.clear();
    for (const Observation& r : rows) {
      if (r.group != g) train.push_back(r);
    }
    const FitResult model = fit(form, train, options);
    if (!model.usable()) continue;
    ++out.folds;
    for (const Observation& r : rows) {
      if (r.group != g || !(r.frame_ms > 0) || !std::isfinite(r.frame_ms)) continue;
      const Prediction p = predict(model, r);
      out.abs_rel_errors.push_back(std::fabs(p.frame_ms - r.frame_ms) / r.frame_ms);
      inside += (p.low_ms <= r.frame_ms && r.frame_ms <= p.high_ms) ? 1 : 0;
      ++out.predictions;
    }
  }
  if (out.predictions > 0) {
    out.median_abs_rel_error = quantile(out.abs_rel_errors, 0.5);
    out.p95_abs_rel_error = quantile(out.abs_rel_errors, 0.95);
    out.coverage90 = inside / static_cast<double>(out.predictions);
  }
  return out;
}

FormChoice choose_form(std::span<const ModelForm> candidates, std::span<const Observation> rows,
                       const FitOptions& options) {
  FormChoice choice;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    choice.results.push_back(cross_validate(candidates[i], rows, options));
    const CvResult& r = choice.results.back();
    if (r.predictions == 0) continue;
    if (choice.index < 0) {
      choice.index = static_cast<int>(i);
      continue;
    }
    const CvResult& best = choice.results[static_cast<std::size_t>(choice.index)];
    const bool better = r.median_abs_rel_error < best.median_abs_rel_error - 1e-12 ||
                        (std::fabs(r.median_abs_rel_error - best.median_abs_rel_error) <= 1e-12 &&
                         candidates[i].terms.size() <
                             candidates[static_cast<std::size_t>(choice.index)].terms.size());
    if (better) choice.index = static_cast<int>(i);
  }
  return choice;
}

}  // namespace frameplan::model
