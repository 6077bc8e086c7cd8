#include "frameplan/fuzzy/hysteresis.h"

#include <cmath>

namespace frameplan::fuzzy {

std::string HysteresisSettings::validate() const {
  if (!(margin >= 0.0 && margin <= 1.0)) return "hysteresis margin must lie in [0, 1]";
  if (consecutive < 1) return "hysteresis consecutive count must be at least 1";
  return {};
}

Hysteresis::Hysteresis(const HysteresisSettings& settings) : settings_(settings) {
  const std::string problem = settings.validate();
  if (!problem.empty()) throw InputError("", {}, problem);
}

void Hysteresis::reset() {
  current_ = -1;
  challenger_ = -1;
  streak_ = 0;
}

int Hysteresis::update(const double* m, std::size_t count) {
  int best = -1;
  for (std::size_t i = 0; i < count; ++i) {
    if (m[i] > 0.0 && (best < 0 || m[i] > m[best])) best = static_cast<int>(i);
  }
  if (best < 0) {  // nothing to choose (no value): hold what we have
    challenger_ = -1;
    streak_ = 0;
    return current_;
  }
  if (current_ < 0 || current_ >= static_cast<int>(count)) {
    current_ = best;
    challenger_ = -1;
    streak_ = 0;
    return current_;
  }
  if (best == current_) {
    challenger_ = -1;
    streak_ = 0;
    return current_;
  }
  if (m[best] - m[current_] >= settings_.margin) {
    current_ = best;
    challenger_ = -1;
    streak_ = 0;
    return current_;
  }
  if (challenger_ == best) {
    ++streak_;
  } else {
    challenger_ = best;
    streak_ = 1;
  }
  if (streak_ >= settings_.consecutive) {
    current_ = best;
    challenger_ = -1;
    streak_ = 0;
  }
  return current_;
}

SelectionHysteresis::SelectionHysteresis(const Engine& engine, const HysteresisSettings& settings)
    : engine_(&engine), per_output_(engine.output_count(), Hysteresis(settings)) {
  std::size_t most = 0;
  for (std::size_t o = 0; o < engine.output_count(); ++o) most = std::max(most, engine.term_count(o));
  memberships_.assign(most, 0.0);
}

void SelectionHysteresis::update(const double* outputs) {
  for (std::size_t o = 0; o < per_output_.size(); ++o) {
    engine_->term_memberships(o, outputs[o], memberships_.data());
    per_output_[o].update(memberships_.data(), engine_->term_count(o));
  }
}

int SelectionHysteresis::selection(std::size_t output) const { return per_output_.at(output).selection(); }

std::string_view SelectionHysteresis::selected_term(std::size_t output) const {
  const int s = selection(output);
  if (s < 0) return {};
  return engine_->term_name(output, static_cast<std::size_t>(s));
}

}  // namespace frameplan::fuzzy
