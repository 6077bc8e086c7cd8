// The thesis's claims C1-C13 (CLAIMS.md), each judged against this machine's measurements.
//
// Every verdict is computed from measured frame times of the reference scene
// (tables_data.h), never from the models: "holds" and "does not hold" say what the
// measurements show, "not measurable here" says which rows are missing (or, for C13, that
// it is a statement about human perception). The test each claim gets, with the figure
// it reads, is in `how`; the numbers it used are in `measured`. The tests:
//
// - C1: gain = FPS(octree_sse, static) / FPS(depth_fail, dynamic) - 1 at 1 and 8 lights.
//   Holds when both gains are positive and the gain at 8 exceeds the gain at 1 (the
//   thesis: +40% and +200%).
// - C2: octree_sse with static lights is the fastest shadow algorithm at every measured
//   light count, and with dynamic lights within kComparable (25%) of depth_fail's FPS.
// - C3: chan_durand is faster than every other volume-based algorithm measured
//   (depth_fail, mccool, thakur, octree_sse, all dynamic) at every count from 1 to 8, and
//   its FPS falls as lights are added.
// - C4: at 1 light, shadow_map's FPS is at most chan_durand's and at least
//   (1 - kSlightly) of it (kSlightly = 20%).
// - C5: among the high-quality algorithms (everything but shadow_map), McCool or Thakur
//   is the second fastest at every count from 1 to 8.
// - C6: from 8 to 16 lights every algorithm loses at least kRapid (30%) of its FPS;
//   shadow_map is faster than chan_durand at every measured count 9-13 (or, with none
//   measured there, at 8) and chan_durand is faster than shadow_map at every count >= 14.
// - C7, C9, C12 (shading, reflection, post): the lowest group is the fastest at every
//   measured light count; the next is within kSlightly (C12: kSomewhat, 40%) of it; the
//   group the thesis uses up to N lights (C7 High: 14, C9 High: 7, C12 High: 15) meets
//   its budget at every measured count <= N.
// - C8 (illumination): High within kSlightly of Low at every count; High meets the budget
//   at every measured count <= 50; from 55 to 65 lights Low and High each lose kRapid.
// - C10 (physics): some CPU level is faster than the same GPU level at some measured object
//   count in 25-125; very_high costs more than high at every measured count.
// - C11 (particles): high meets the budget at every measured count in 1500-7500;
//   very_high costs more than high at every measured count.
// - C13: not measurable by a machine.
#pragma once

#include <string>
#include <vector>

#include "frameplan/validate/figures_accuracy.h"
#include "frameplan/validate/tables_data.h"

namespace frameplan::validate {

enum class Verdict { kHolds, kDoesNotHold, kNotMeasurable };

// "holds", "does not hold", "not measurable here".
const char* verdict_name(Verdict v);

struct ClaimVerdict {
  std::string id;         // "C1"
  std::string statement;  // the claim, as CLAIMS.md words it
  std::string figure;     // the figure of the report it reads, e.g. "Fig 4.3"
  Verdict verdict = Verdict::kNotMeasurable;
  std::string how;       // the test applied
  std::string measured;  // the numbers it used, or what is missing
};

inline constexpr double kSlightly = 0.20;
inline constexpr double kSomewhat = 0.40;
inline constexpr double kComparable = 0.25;
inline constexpr double kRapid = 0.30;

// C1-C13 in order; `accuracy` (accuracy against time, figures_accuracy.h) gives C4 its
// map-size half.
std::vector<ClaimVerdict> evaluate_claims(const Measurements& m,
                                          const std::vector<AccuracySubsystem>& accuracy = {});

}  // namespace frameplan::validate
