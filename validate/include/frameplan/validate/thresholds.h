// Re-derivation of the thesis's count thresholds from the measurements: for each
// quality level the thesis says is "used up to" some count (C7-C12, T4.4-T4.13: 14 and
// fewer than 8 lights for shading high and very high, 50 for illumination high, 7 for
// reflection high, 15 for post high, 125 objects for physics high, 7500 particles for
// particles high), the largest measured count at which that level still meets the frame
// budget on this machine, beside the thesis's figure. Shadow crossovers are crossovers.h.
#pragma once

#include <string>
#include <vector>

#include "frameplan/validate/tables_data.h"

namespace frameplan::validate {

struct CountThreshold {
  std::string variant;   // "illumination.high", "physics.cpu.high", ...
  std::string quantity;  // "lights", "objects" or "particles"
  int thesis = 0;        // the thesis's threshold: used up to this count
  std::string source;    // the claim and table it comes from
  // The largest measured count at which the variant met its budget, every smaller
  // measured count meeting it too; 0 when it meets it at none; -1 when not measured.
  int here = -1;
  std::vector<std::pair<int, double>> fps;  // measured (count, FPS), ascending
};

// One row per thesis threshold, in the thesis's order. Physics and particles on each device.
std::vector<CountThreshold> count_thresholds(const Measurements& m);

}  // namespace frameplan::validate
