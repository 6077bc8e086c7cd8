#include "frameplan/measure/stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <vector>

namespace frameplan::measure {
namespace {

double median_of_sorted(const std::vector<double>& v) {
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// log of C(n, i) / 2^n.
double log_binomial_half(std::size_t n, std::size_t i) {
  return std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) - n * std::log(2.0);
}

}  // namespace

double Summary::relative_half_width() const {
  const double width = ci_high - ci_low;
  if (median == 0) return width == 0 ? 0 : std::numeric_limits<double>::infinity();
  return width / (2 * std::fabs(median));
}

Summary summarize(std::span<const double> samples, double level) {
  if (!(level > 0 && level < 1)) {
    std::fprintf(stderr, "summarize: level %g outside (0, 1)\n", level);
    std::abort();
  }
  Summary s;
  s.count = samples.size();
  if (samples.empty()) return s;
  std::vector<double> v(samples.begin(), samples.end());
  for (double x : v) {
    if (!std::isfinite(x)) {
      std::fprintf(stderr, "summarize: non-finite sample\n");
      std::abort();
    }
  }
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  s.median = median_of_sorted(v);
  s.min = v.front();
  s.max = v.back();
  std::vector<double> dev(n);
  for (std::size_t i = 0; i < n; ++i) dev[i] = std::fabs(v[i] - s.median);
  std::sort(dev.begin(), dev.end());
  s.mad = median_of_sorted(dev);

  // Symmetric order statistics: v[j] lies above the true median exactly when at most j
  // samples fall below it, so [v[j], v[n-1-j]] (0-based) covers the median with
  // probability 1 - 2 P(B <= j), B ~ Binomial(n, 1/2). Take the largest j that still
  // reaches `level`.
  double tail = 0;       // P(B <= j)
  std::size_t best = n;  // none found yet
  for (std::size_t j = 0; 2 * j + 1 < n; ++j) {
    tail += std::exp(log_binomial_half(n, j));
    const double coverage = 1 - 2 * tail;
    if (coverage >= level) {
      best = j;
    } else {
      break;
    }
  }
  if (best == n) {
    s.ci_low = s.min;
    s.ci_high = s.max;
    s.coverage = 1 - 2 * std::exp(log_binomial_half(n, 0));
  } else {
    s.ci_low = v[best];
    s.ci_high = v[n - 1 - best];
    double tail_best = 0;  // P(B <= best)
    for (std::size_t j = 0; j <= best; ++j) tail_best += std::exp(log_binomial_half(n, j));
    s.coverage = 1 - 2 * tail_best;
  }
  return s;
}

}  // namespace frameplan::measure
