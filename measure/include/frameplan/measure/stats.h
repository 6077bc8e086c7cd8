// Robust summaries of repeated timings: median, MAD and a distribution-free confidence
// interval for the median.
//
// Frame times on a shared machine are skewed and have outliers, so frameplan reports the
// median with the median absolute deviation (MAD, unscaled: for normal data the standard
// deviation is about 1.4826 x MAD) and an interval for the median taken from order
// statistics (the binomial argument: the median lies between the j-th and k-th smallest
// of n samples with probability sum_{i=j}^{k-1} C(n,i) / 2^n), which assumes nothing about
// the distribution but independence. Used by the sweeps (repeat until the interval is
// within 3% of the median) and stored with every summary row.
#pragma once

#include <cstddef>
#include <span>

namespace frameplan::measure {

struct Summary {
  std::size_t count = 0;
  double median = 0;
  double mad = 0;
  double min = 0;
  double max = 0;
  // The interval for the median and the coverage it reaches. With fewer than 6 samples
  // no pair of order statistics reaches the requested level: the interval is then
  // [min, max] and `coverage` says how much it covers.
  double ci_low = 0;
  double ci_high = 0;
  double coverage = 0;

  // (ci_high - ci_low) / (2 median); infinity for a median of 0 with a nonzero width.
  double relative_half_width() const;
};

// Summarises `samples` (any order; non-finite values are a programmer error and abort).
// `level` is the interval's requested coverage, in (0, 1). An empty span gives count 0.
Summary summarize(std::span<const double> samples, double level = 0.95);

}  // namespace frameplan::measure
