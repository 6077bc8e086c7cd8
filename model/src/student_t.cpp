// Student-t quantiles from the regularised incomplete beta function (continued
// fraction, modified Lentz), inverted by bisection: exact to ~1e-12, no table.
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "frameplan/model/fit.h"

namespace frameplan::model {
namespace {

double beta_continued_fraction(double a, double b, double x) {
  const double tiny = 1e-300;
  double c = 1, d = 1 - (a + b) * x / (a + 1);
  if (std::fabs(d) < tiny) d = tiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= 300; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a + m2 - 1) * (a + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < tiny) d = tiny;
    c = 1 + aa / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1));
    d = 1 + aa * d;
    if (std::fabs(d) < tiny) d = tiny;
    c = 1 + aa / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1) < 1e-15) break;
  }
  return h;
}

double regularized_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                                a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1) / (a + b + 2)) return front * beta_continued_fraction(a, b, x) / a;
  return 1 - front * beta_continued_fraction(b, a, 1 - x) / b;
}

// P(|T| <= t) for dof degrees of freedom.
double two_sided_t(double t, int dof) {
  const double nu = dof;
  return 1 - regularized_beta(nu / 2, 0.5, nu / (nu + t * t));
}

double compute_student_t_quantile(double level, int dof) {
  if (dof <= 0) {
    // No degrees of freedom: the normal quantile (the caller says the interval rests
    // on the assumed noise alone).
    double lo = 0, hi = 40;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (std::erf(mid / std::sqrt(2.0)) < level ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
  double lo = 0, hi = 1;
  while (two_sided_t(hi, dof) < level) hi *= 2;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (two_sided_t(mid, dof) < level ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

double student_t_quantile(double level, int dof) {
  if (!(level > 0 && level < 1)) return std::numeric_limits<double>::quiet_NaN();
  // Every prediction asks, mostly for the same few (level, dof): each answer is 200
  // bisection steps of an incomplete beta function, a quarter of a fit's time uncached.
  thread_local std::map<std::pair<double, int>, double> known;
  const auto key = std::make_pair(level, dof);
  if (auto it = known.find(key); it != known.end()) return it->second;
  const double t = compute_student_t_quantile(level, dof);
  if (known.size() > 4096) known.clear();
  known.emplace(key, t);
  return t;
}

}  // namespace frameplan::model
