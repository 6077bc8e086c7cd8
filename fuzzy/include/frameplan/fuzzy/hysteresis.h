// Hysteresis over decisions: a selection changes only when the new winner wins clearly
// (by `margin` in membership at the crisp value) or steadily (for `consecutive`
// evaluations in a row), so a scene near a boundary between two variants does not flicker
// between them frame after frame.
//
// Defaults, and why:
// - margin 0.1: memberships are in [0, 1]; near a crossing of two terms the winner's lead
//   grows by about the slope of the terms times the change of the crisp value. A tenth of
//   the membership scale is well above the frame-to-frame jitter of measured loads (a few
//   per cent of the budget) yet small enough that a real change of scene switches at once.
// - consecutive 3: a lead that persists for three evaluations (50 ms at 60 FPS) is not
//   jitter; one- or two-frame spikes (a hitch, a garbage collection, a shader compile) are
//   ignored, and the lag is too short to see.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "frameplan/fuzzy/engine.h"

namespace frameplan::fuzzy {

struct HysteresisSettings {
  double margin = 0.1;
  int consecutive = 3;

  // What is wrong, or empty.
  std::string validate() const;
};

// One decision (one output's term).
class Hysteresis {
 public:
  explicit Hysteresis(const HysteresisSettings& settings = {});

  // memberships[count]: each candidate's membership at the new crisp value. Returns the
  // selection held after this evaluation; -1 until something has been selected.
  int update(const double* memberships, std::size_t count);
  int selection() const { return current_; }
  void reset();

 private:
  HysteresisSettings settings_;
  int current_ = -1;
  int challenger_ = -1;
  int streak_ = 0;
};

// One Hysteresis per output of an engine, fed with the engine's crisp outputs.
class SelectionHysteresis {
 public:
  SelectionHysteresis(const Engine& engine, const HysteresisSettings& settings = {});

  // outputs[engine.output_count()], as Engine::evaluate wrote them.
  void update(const double* outputs);
  // The held term index of an output, or -1.
  int selection(std::size_t output) const;
  // The held term's name, or empty.
  std::string_view selected_term(std::size_t output) const;

 private:
  const Engine* engine_;
  std::vector<Hysteresis> per_output_;
  std::vector<double> memberships_;
};

}  // namespace frameplan::fuzzy
