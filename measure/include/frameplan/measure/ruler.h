// A ruler: one short, fixed drawn configuration a command measures before and after its own
// real runs, so it can say how far the machine's speed moved while it measured. The hosts
// this runs on drift by more than a model's error over minutes; a figure measured across
// such a drift carries it, and the two readings show how much.
//
// The ruler frame is the base frame of the car at 320x180 with two dynamic lights: the
// ambient pass and the lit pass that every drawn configuration has, a few milliseconds on
// llvmpipe, read over the camera's whole swing (frame_harness.h) in under a second.
#pragma once

#include <string>

#include "frameplan/measure/frame_harness.h"

namespace frameplan::measure {

scene::SceneSpec ruler_spec();

struct RulerReading {
  bool measured = false;
  double median_ms = 0;
  double ci_low_ms = 0, ci_high_ms = 0;  // the median's 95% interval
  int frames = 0;
  std::string error;  // why it was not measured
};

// Measures the ruler with `harness`'s platform and pinning (its own repetition). Never
// throws: a ruler that cannot be drawn says why in `error`.
RulerReading read_ruler(const HarnessOptions& harness);

struct Drift {
  RulerReading before, after;
  // after / before - 1; 0 unless both were measured.
  double relative() const;
  // Whether the readings' intervals are apart (the move is more than the ruler's own noise).
  bool significant() const;
  // One line: the ruler, both readings, the drift as a signed percentage, and whether it
  // is beyond the ruler's own noise (or why it is unknown).
  std::string line() const;
};

}  // namespace frameplan::measure
