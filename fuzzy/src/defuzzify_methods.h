// Internal: what the defuzzifiers' files share: the exact methods on piecewise-linear
// shapes (defuzzify_exact.cpp) that the dispatcher (defuzzify.cpp) calls, the zero-width
// spikes' centroid both fall back to, and two small norm helpers.
#pragma once

#include "compiled.h"
#include "frameplan/fuzzy/operators.h"

namespace frameplan::fuzzy::internal {

inline bool sum_like(SNorm s) {
  return s == SNorm::kUnboundedSum || s == SNorm::kBoundedSum || s == SNorm::kNormalizedSum;
}

inline double implicate(TNorm implication, double mu, double degree) {
  return compute(implication, mu, degree);
}

struct Moments {
  double area = 0.0;
  double moment = 0.0;  // about the range's minimum
};

enum class Maximum { kMean, kSmallest, kLargest };

// Spikes of zero width: centre of gravity of their positions (nan if none).
double spikes_centroid(const OutputShape& s);

// Exact (defuzzify_exact.cpp): area and moment, the maxima, the bisector.
Moments linear_moments(const OutputShape& s, Scratch& w);
double linear_maximum(const OutputShape& s, Scratch& w, Maximum which);
double linear_bisector(const OutputShape& s, Scratch& w);

}  // namespace frameplan::fuzzy::internal
