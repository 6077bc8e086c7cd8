#include "frameplan/model/cross_validation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace frameplan::model {
namespace {

double share(const std::vector<bool>& v) {
  if (v.empty()) return 0;
  int inside = 0;
  for (bool b : v) inside += b ? 1 : 0;
  return inside / static_cast<double>(v.size());
}

void finish(CvResult& out) {
  if (out.predictions == 0) return;
  out.median_abs_rel_error = quantile(out.abs_rel_errors, 0.5);
  out.p95_abs_rel_error = quantile(out.abs_rel_errors, 0.95);
  out.inside90 = out.inside90_raw;
  out.coverage90_raw = share(out.inside90_raw);
  out.coverage90 = out.coverage90_raw;
}

// `fixed_half`: the part of the interval not scaled (the base's, calibrated); `half`: the
// fold model's own covariance half-width; `raw_half`: the whole uncalibrated half-width.
void record(CvResult& out, std::size_t index, double measured, double predicted, double base,
            double fixed_half, double half, double raw_half) {
  const double e = std::fabs(predicted - measured);
  out.abs_rel_errors.push_back(e / measured);
  out.row_index.push_back(index);
  out.predicted_ms.push_back(predicted);
  out.base_ms.push_back(base);
  out.inside90_raw.push_back(e <= raw_half);
  const double need = e * e - fixed_half * fixed_half;
  double score = 0;
  if (need > 0) score = half > 0 ? std::min(std::sqrt(need) / half, kMaxScore) : kMaxScore;
  out.scores.push_back(score);
  ++out.predictions;
}

bool measured(const Observation& r) { return r.frame_ms > 0 && std::isfinite(r.frame_ms); }

}  // namespace

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * (static_cast<double>(v.size()) - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double target_distance(const CvResult& r) {
  return std::max(r.median_abs_rel_error / 0.05, r.p95_abs_rel_error / 0.15);
}

double conformal_scale(std::vector<double> scores, double level) {
  if (scores.empty()) return 1;
  std::sort(scores.begin(), scores.end());
  const double n = static_cast<double>(scores.size());
  const auto k = static_cast<std::size_t>(std::ceil(level * (n + 1) - 1e-9));
  return scores[std::min(std::max<std::size_t>(k, 1), scores.size()) - 1];
}

void calibrate_nested(CvResult& cv, std::span<const std::string> labels,
                      const std::function<std::vector<double>(const std::string&)>& rerun,
                      double level) {
  std::map<std::string, double> scale_without;
  cv.inside90.assign(cv.scores.size(), false);
  for (std::size_t j = 0; j < cv.scores.size(); ++j) {
    const std::string& g = labels[cv.row_index[j]];
    auto it = scale_without.find(g);
    if (it == scale_without.end())
      it = scale_without.emplace(g, conformal_scale(rerun(g), level)).first;
    cv.inside90[j] = cv.scores[j] <= it->second;
  }
  cv.coverage90 = share(cv.inside90);
}

CvResult cross_validate(const ModelForm& form, std::span<const Observation> rows,
                        const FitOptions& options) {
  CvResult out;
  std::set<std::string> groups;
  for (const Observation& r : rows) groups.insert(r.group);
  if (groups.size() < 2) return out;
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
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Observation& r = rows[i];
      if (r.group != g || !measured(r)) continue;
      const Prediction p = predict(model, r);
      const double half = p.high_ms - p.frame_ms;
      record(out, i, r.frame_ms, r.offset_ms + p.frame_ms, 0, 0, half, half);
    }
  }
  finish(out);
  return out;
}

CvResult cross_validate_on_base(const ModelForm& form, std::span<const Observation> rows,
                                const ModelForm& base_form, std::span<const Observation> base_rows,
                                const FitOptions& options, double base_interval_scale,
                                std::span<const std::string> replaces_base,
                                BaseFolds* base_folds) {
  CvResult out;
  std::set<std::string> groups;
  for (const Observation& r : rows) groups.insert(r.group);
  if (groups.size() < 2) return out;
  std::vector<Observation> base_train, train;
  for (const std::string& g : groups) {
    FitResult fitted_here;
    const FitResult* found = nullptr;
    if (base_folds != nullptr) {
      const auto it = base_folds->find(g);
      if (it != base_folds->end()) found = &it->second;
    }
    if (found == nullptr) {
      base_train.clear();
      for (const Observation& r : base_rows) {
        if (r.group != g) base_train.push_back(r);
      }
      fitted_here = fit(base_form, base_train, options);
      found = base_folds != nullptr ? &base_folds->emplace(g, std::move(fitted_here)).first->second
                                    : &fitted_here;
    }
    const FitResult& whole_base = *found;
    if (!whole_base.usable()) continue;
    const FitResult base = without_terms(whole_base, replaces_base);
    train.clear();
    for (const Observation& r : rows) {
      if (r.group == g) continue;
      Observation o = r;
      o.offset_ms = predict(base, r).frame_ms;
      train.push_back(o);
    }
    const FitResult model = fit(form, train, options);
    if (!model.usable()) continue;
    ++out.folds;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (rows[i].group != g || !measured(rows[i])) continue;
      Observation o = rows[i];
      const Prediction b = predict(base, o);
      o.offset_ms = b.frame_ms;
      const Prediction p = predict(model, o);
      const double frame = b.frame_ms + p.frame_ms;
      const double hb = b.high_ms - b.frame_ms, hp = p.high_ms - p.frame_ms;
      record(out, i, o.frame_ms, frame, b.frame_ms, base_interval_scale * hb, hp,
             std::sqrt(hb * hb + hp * hp));
    }
  }
  finish(out);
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
    const double d = target_distance(r), best_d = target_distance(best);
    const bool better =
        d < best_d - 1e-12 || (std::fabs(d - best_d) <= 1e-12 &&
                               candidates[i].terms.size() <
                                   candidates[static_cast<std::size_t>(choice.index)].terms.size());
    if (better) choice.index = static_cast<int>(i);
  }
  return choice;
}

}  // namespace frameplan::model
