#include "frameplan/model/cross_validation.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace frameplan::model {
namespace {

void finish(CvResult& out) {
  if (out.predictions == 0) return;
  int inside = 0;
  for (bool b : out.inside90) inside += b ? 1 : 0;
  out.median_abs_rel_error = quantile(out.abs_rel_errors, 0.5);
  out.p95_abs_rel_error = quantile(out.abs_rel_errors, 0.95);
  out.coverage90 = inside / static_cast<double>(out.predictions);
}

void record(CvResult& out, std::size_t index, double measured, double predicted, double low,
            double high) {
  out.abs_rel_errors.push_back(std::fabs(predicted - measured) / measured);
  out.row_index.push_back(index);
  out.inside90.push_back(low <= measured && measured <= high);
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
      record(out, i, r.frame_ms, r.offset_ms + p.frame_ms, r.offset_ms + p.low_ms,
             r.offset_ms + p.high_ms);
    }
  }
  finish(out);
  return out;
}

CvResult cross_validate_on_base(const ModelForm& form, std::span<const Observation> rows,
                                const ModelForm& base_form, std::span<const Observation> base_rows,
                                const FitOptions& options) {
  CvResult out;
  std::set<std::string> groups;
  for (const Observation& r : rows) groups.insert(r.group);
  if (groups.size() < 2) return out;
  std::vector<Observation> base_train, train;
  for (const std::string& g : groups) {
    base_train.clear();
    for (const Observation& r : base_rows) {
      if (r.group != g) base_train.push_back(r);
    }
    const FitResult base = fit(base_form, base_train, options);
    if (!base.usable()) continue;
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
      const double hb = 0.5 * (b.high_ms - b.low_ms), hp = 0.5 * (p.high_ms - p.low_ms);
      const double half = std::sqrt(hb * hb + hp * hp);
      record(out, i, o.frame_ms, frame, std::max(0.0, frame - half), frame + half);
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
    const bool better = r.median_abs_rel_error < best.median_abs_rel_error - 1e-12 ||
                        (std::fabs(r.median_abs_rel_error - best.median_abs_rel_error) <= 1e-12 &&
                         candidates[i].terms.size() <
                             candidates[static_cast<std::size_t>(choice.index)].terms.size());
    if (better) choice.index = static_cast<int>(i);
  }
  return choice;
}

}  // namespace frameplan::model
