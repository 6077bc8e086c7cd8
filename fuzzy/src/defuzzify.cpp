// Defuzzification of an aggregated Mamdani output.
//
// Exact (piecewise-linear terms, MIN/PROD implication, MAX/UMAX/BSUM/NSUM aggregation):
// the aggregated shape is itself piecewise linear. Its breakpoints are the terms' vertices,
// the points where a term crosses its clipping level (MIN), the points where two terms
// cross (MAX; found per interval while tracing the upper envelope) and where the sum
// reaches 1 (BSUM). Area, moment and the bisector are integrated in closed form on each
// linear piece; the maxima are read off the vertices.
//
// Adaptive (any other shape or norm): adaptive Simpson quadrature between the terms'
// characteristic points, to `tolerance` times the range on the crisp value; the maxima by
// a grid of kAdaptiveGrid samples plus the terms' characteristic points, refined by golden
// section (peaks) and bisection (plateau edges).
//
// Sampled: fuzzylite 6's IntegralDefuzzifier convention, `resolution` samples at
// minimum + (i + 0.5) dx, with its 1e-6 comparison slack, so results compare one to one.
//
// This file: the dispatcher, the adaptive and sampled methods, singletons, and the
// aggregated membership they sample (the exact methods are in defuzzify_exact.cpp, the
// engine's tabulated centroid in defuzzify_table.cpp).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>

#include "compiled.h"
#include "defuzzify_methods.h"

namespace frameplan::fuzzy::internal {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kFuzzyliteEpsilon = 1e-6;  // fl::fuzzylite::macheps()

// ---- Adaptive ----------------------------------------------------------------------

// Sorted characteristic points of the active terms inside the range, with both ends.
std::size_t characteristic_points(const OutputShape& s, Scratch& w) {
  double* ev = w.events.data();
  std::size_t ne = 0;
  ev[ne++] = s.minimum;
  ev[ne++] = s.maximum;
  for (std::size_t k = 0; k < s.count; ++k) {
    const CompiledTerm& t = s.terms[s.active[k].term];
    const bool pairs = t.shape == TermShape::kDiscrete;
    for (std::uint32_t j = 0; j < t.param_count; j += pairs ? 2 : 1) {
      double x = t.params[j];
      if (t.shape == TermShape::kCosine && j == 1) continue;
      if (t.shape == TermShape::kSShape || t.shape == TermShape::kZShape) {
        if (j == 1) {
          const double mid = 0.5 * (t.params[0] + t.params[1]);
          if (mid > s.minimum && mid < s.maximum) ev[ne++] = mid;
        }
      }
      if (t.shape == TermShape::kCosine) {
        for (double e : {x - 0.5 * t.params[1], x + 0.5 * t.params[1]}) {
          if (e > s.minimum && e < s.maximum) ev[ne++] = e;
        }
      }
      // Parameters that are widths, slopes or deviations are not positions; keeping them
      // only adds harmless split points.
      if (x > s.minimum && x < s.maximum) ev[ne++] = x;
    }
  }
  std::sort(ev, ev + ne);
  return static_cast<std::size_t>(std::unique(ev, ev + ne) - ev);
}

struct Pair {
  double a = 0.0;  // integral of mu
  double m = 0.0;  // integral of (x - minimum) mu
};

struct Simpson {
  const OutputShape& s;
  double eps_a;
  double eps_m;
  double span;

  Pair rule(double a, double b, double fa, double fm, double fb) const {
    const double h = (b - a) / 6.0, lo = s.minimum;
    const double m = 0.5 * (a + b);
    return {h * (fa + 4.0 * fm + fb),
            h * (fa * (a - lo) + 4.0 * fm * (m - lo) + fb * (b - lo))};
  }

  Pair adapt(double a, double b, double fa, double fm, double fb, Pair whole, int depth) const {
    const double m = 0.5 * (a + b);
    const double lm = 0.5 * (a + m), rm = 0.5 * (m + b);
    const double flm = aggregated(s, lm), frm = aggregated(s, rm);
    const Pair left = rule(a, m, fa, flm, fm), right = rule(m, b, fm, frm, fb);
    const double da = left.a + right.a - whole.a, dm = left.m + right.m - whole.m;
    const double share = (b - a) / span;
    if (depth <= 0 || (std::abs(da) <= 15.0 * eps_a * share && std::abs(dm) <= 15.0 * eps_m * share)) {
      return {left.a + right.a + da / 15.0, left.m + right.m + dm / 15.0};
    }
    const Pair l = adapt(a, m, fa, flm, fm, left, depth - 1);
    const Pair r = adapt(m, b, fm, frm, fb, right, depth - 1);
    return {l.a + r.a, l.m + r.m};
  }

  Pair integrate(double a, double b) const {
    // Start from 8 panels so that narrow features between the split points are seen.
    Pair total;
    constexpr int kPanels = 8;
    const double h = (b - a) / kPanels;
    double fa = aggregated(s, a);
    for (int i = 0; i < kPanels; ++i) {
      const double x0 = a + i * h, x1 = i + 1 == kPanels ? b : a + (i + 1) * h;
      const double fm = aggregated(s, 0.5 * (x0 + x1)), fb = aggregated(s, x1);
      const Pair p = adapt(x0, x1, fa, fm, fb, rule(x0, x1, fa, fm, fb), 40);
      total.a += p.a;
      total.m += p.m;
      fa = fb;
    }
    return total;
  }
};

Simpson make_simpson(const OutputShape& s, double tolerance) {
  const double span = s.maximum - s.minimum;
  // A coarse estimate of the area sets the absolute tolerances: with |dA| <= tol A / 4 and
  // |dM| <= tol R A / 4 the centroid is off by at most tol R / 2.
  constexpr int kCoarse = 256;
  double coarse = 0.0;
  for (int i = 0; i < kCoarse; ++i) coarse += aggregated(s, s.minimum + (i + 0.5) * span / kCoarse);
  coarse *= span / kCoarse;
  const double area = coarse > 0.0 ? coarse : span * 1e-6;
  return Simpson{s, tolerance * area / 4.0, tolerance * span * area / 4.0, span};
}

double adaptive_centroid(const OutputShape& s, Scratch& w, double tolerance, bool bisector) {
  const std::size_t n = characteristic_points(s, w);
  const Simpson simpson = make_simpson(s, tolerance);
  double* ev = w.events.data();
  double* cum = w.candidates_y.data();  // cumulative area at each split point
  Pair total;
  cum[0] = 0.0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Pair p = simpson.integrate(ev[i], ev[i + 1]);
    total.a += p.a;
    total.m += p.m;
    cum[i + 1] = total.a;
  }
  if (!(total.a > 0.0)) return spikes_centroid(s);
  if (!bisector) return s.minimum + total.m / total.a;
  const double target = 0.5 * total.a;
  std::size_t i = 0;
  while (i + 2 < n && cum[i + 1] < target) ++i;
  double lo = ev[i], hi = ev[i + 1];
  const double base = cum[i];
  const double x_tol = tolerance * simpson.span * 0.25;
  for (int it = 0; it < 200 && hi - lo > x_tol; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (base + simpson.integrate(ev[i], mid).a < target) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

double adaptive_maximum(const OutputShape& s, Scratch& w, double tolerance, Maximum which) {
  const std::size_t ne = characteristic_points(s, w);
  double* cx = w.candidates_x.data();
  double* cy = w.candidates_y.data();
  std::size_t n = 0;
  const double span = s.maximum - s.minimum;
  for (std::size_t i = 0; i < kAdaptiveGrid; ++i) cx[n++] = s.minimum + span * i / (kAdaptiveGrid - 1);
  for (std::size_t i = 0; i < ne; ++i) cx[n++] = w.events[i];
  std::sort(cx, cx + n);
  n = static_cast<std::size_t>(std::unique(cx, cx + n) - cx);
  std::size_t best = 0;
  for (std::size_t i = 0; i < n; ++i) {
    cy[i] = aggregated(s, cx[i]);
    if (cy[i] > cy[best]) best = i;
  }
  if (!(cy[best] > 0.0)) return spikes_centroid(s);
  // Golden-section refinement of the best peak between its neighbours.
  double ymax = cy[best];
  double peak_x = cx[best];
  {
    double a = cx[best == 0 ? 0 : best - 1], b = cx[best + 1 < n ? best + 1 : n - 1];
    constexpr double kG = 0.6180339887498949;
    double c = b - kG * (b - a), d = a + kG * (b - a);
    double fc = aggregated(s, c), fd = aggregated(s, d);
    for (int it = 0; it < 100 && b - a > tolerance * span * 1e-3; ++it) {
      if (fc >= fd) {
        b = d; d = c; fd = fc; c = b - kG * (b - a); fc = aggregated(s, c);
      } else {
        a = c; c = d; fc = fd; d = a + kG * (b - a); fd = aggregated(s, d);
      }
    }
    const double xm = 0.5 * (a + b), ym = aggregated(s, xm);
    if (ym > ymax) {
      ymax = ym;
      peak_x = xm;
      // Keep the candidates sorted: put the refined peak in place of the grid point.
      cx[best] = xm;
      cy[best] = ym;
      std::size_t j = best;
      while (j > 0 && cx[j - 1] > cx[j]) { std::swap(cx[j - 1], cx[j]); std::swap(cy[j - 1], cy[j]); --j; }
      while (j + 1 < n && cx[j + 1] < cx[j]) { std::swap(cx[j + 1], cx[j]); std::swap(cy[j + 1], cy[j]); ++j; }
    }
  }
  (void)peak_x;
  const double thr = ymax * (1.0 - 1e-12);
  const double x_tol = tolerance * span;
  // The edge between a point below thr (below) and one at or above it (above).
  const auto edge = [&](double below, double above) {
    for (int it = 0; it < 200 && std::abs(above - below) > x_tol; ++it) {
      const double mid = 0.5 * (below + above);
      if (aggregated(s, mid) >= thr) above = mid; else below = mid;
    }
    return above;
  };
  std::size_t first = 0;
  while (first < n && cy[first] < thr) ++first;
  const double smallest = first == 0 ? cx[0] : edge(cx[first - 1], cx[first]);
  if (which == Maximum::kSmallest) return smallest;
  if (which == Maximum::kLargest) {
    std::size_t last = n - 1;
    while (last > 0 && cy[last] < thr) --last;
    return last + 1 == n ? cx[n - 1] : edge(cx[last + 1], cx[last]);
  }
  std::size_t end = first;
  while (end + 1 < n && cy[end + 1] >= thr) ++end;
  const double largest = end + 1 == n ? cx[n - 1] : edge(cx[end + 1], cx[end]);
  return 0.5 * (smallest + largest);
}

// ---- Sampled (fuzzylite 6) -----------------------------------------------------------

bool fl_gt(double a, double b) { return !(a == b || std::abs(a - b) < kFuzzyliteEpsilon) && a > b; }
bool fl_eq(double a, double b) { return a == b || std::abs(a - b) < kFuzzyliteEpsilon; }
bool fl_le(double a, double b) { return fl_eq(a, b) || a < b; }
bool fl_ge(double a, double b) { return fl_eq(a, b) || a > b; }

double sampled(const OutputShape& s, Defuzzifier method, int resolution) {
  const double lo = s.minimum, hi = s.maximum;
  const double dx = (hi - lo) / resolution;
  switch (method) {
    case Defuzzifier::kCentroid: {
      double area = 0.0, xc = 0.0;
      for (int i = 0; i < resolution; ++i) {
        const double x = lo + (i + 0.5) * dx, y = aggregated(s, x);
        xc += y * x;
        area += y;
      }
      return area > 0.0 ? xc / area : kNan;
    }
    case Defuzzifier::kBisector: {
      int counter = resolution, left = 0, right = 0;
      double left_area = 0.0, right_area = 0.0, x_left = lo, x_right = hi;
      while (counter-- > 0) {
        if (fl_le(left_area, right_area)) {
          x_left = lo + (left + 0.5) * dx;
          left_area += aggregated(s, x_left);
          ++left;
        } else {
          x_right = hi - (right + 0.5) * dx;
          right_area += aggregated(s, x_right);
          ++right;
        }
      }
      const double total = left_area + right_area;
      return total > 0.0 ? (left_area * x_right + right_area * x_left) / total : kNan;
    }
    case Defuzzifier::kMeanOfMaximum: {
      double ymax = -1.0, xs = lo, xl = hi;
      bool same_plateau = false;
      for (int i = 0; i < resolution; ++i) {
        const double x = lo + (i + 0.5) * dx, y = aggregated(s, x);
        if (fl_gt(y, ymax)) {
          ymax = y;
          xs = xl = x;
          same_plateau = true;
        } else if (same_plateau && fl_eq(y, ymax)) {
          xl = x;
        } else if (y < ymax && !fl_eq(y, ymax)) {
          same_plateau = false;
        }
      }
      return ymax > 0.0 ? 0.5 * (xl + xs) : kNan;
    }
    case Defuzzifier::kSmallestOfMaximum:
    case Defuzzifier::kLargestOfMaximum: {
      const bool smallest = method == Defuzzifier::kSmallestOfMaximum;
      double ymax = -1.0, xm = lo;
      for (int i = 0; i < resolution; ++i) {
        const double x = lo + (i + 0.5) * dx, y = aggregated(s, x);
        if (smallest ? fl_gt(y, ymax) : fl_ge(y, ymax)) {
          ymax = y;
          xm = x;
        }
      }
      return ymax > 0.0 ? xm : kNan;
    }
    default:
      return kNan;
  }
}

}  // namespace

// Spikes of zero width: centre of gravity of their positions (nan if none).
double spikes_centroid(const OutputShape& s) {
  double num = 0.0, den = 0.0;
  for (std::size_t k = 0; k < s.count; ++k) {
    const CompiledTerm& t = s.terms[s.active[k].term];
    if (std::isnan(t.spike_at) || t.spike_at < s.minimum || t.spike_at > s.maximum) continue;
    const double y = implicate(s.active[k].implication, t.height, s.active[k].degree);
    num += y * t.spike_at;
    den += y;
  }
  return den > 0.0 ? num / den : kNan;
}

bool exact_applies(const OutputShape& s) {
  if (s.aggregation != SNorm::kMaximum && !sum_like(s.aggregation)) return false;
  for (std::size_t k = 0; k < s.count; ++k) {
    const ActiveTerm& at = s.active[k];
    if (at.implication != TNorm::kMinimum && at.implication != TNorm::kAlgebraicProduct) return false;
    if (!is_piecewise_linear(s.terms[at.term].shape)) return false;
  }
  return true;
}

double aggregated(const OutputShape& s, double x) {
  double acc = 0.0;
  for (std::size_t k = 0; k < s.count; ++k) {
    const ActiveTerm& at = s.active[k];
    const double mu = term_membership(s.terms[at.term], x);
    acc = compute(s.aggregation, acc, implicate(at.implication, mu, at.degree));
  }
  return acc;
}

double defuzzify_shape(const OutputShape& s, Defuzzifier method, Method how, bool exact_shape,
                       int resolution, double tolerance, Scratch& w) {
  if (how == Method::kSampled) return sampled(s, method, resolution);
  const bool exact = how == Method::kExact && exact_shape;
  switch (method) {
    case Defuzzifier::kCentroid:
      if (exact) {
        const Moments m = linear_moments(s, w);
        return m.area > 0.0 ? s.minimum + m.moment / m.area : spikes_centroid(s);
      }
      return adaptive_centroid(s, w, tolerance, false);
    case Defuzzifier::kBisector:
      return exact ? linear_bisector(s, w) : adaptive_centroid(s, w, tolerance, true);
    case Defuzzifier::kMeanOfMaximum:
      return exact ? linear_maximum(s, w, Maximum::kMean)
                   : adaptive_maximum(s, w, tolerance, Maximum::kMean);
    case Defuzzifier::kSmallestOfMaximum:
      return exact ? linear_maximum(s, w, Maximum::kSmallest)
                   : adaptive_maximum(s, w, tolerance, Maximum::kSmallest);
    case Defuzzifier::kLargestOfMaximum:
      return exact ? linear_maximum(s, w, Maximum::kLargest)
                   : adaptive_maximum(s, w, tolerance, Maximum::kLargest);
    default:
      return kNan;
  }
}

double defuzzify_singletons(const CompiledTerm* terms, const double* degree, std::size_t count,
                            Defuzzifier method) {
  double num = 0.0, den = 0.0, ymax = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    num += degree[i] * terms[i].params[0];
    den += degree[i];
    ymax = std::max(ymax, degree[i]);
  }
  if (!(den > 0.0)) return kNan;
  switch (method) {
    case Defuzzifier::kWeightedSum:
      return num;
    case Defuzzifier::kSmallestOfMaximum:
    case Defuzzifier::kLargestOfMaximum:
    case Defuzzifier::kMeanOfMaximum: {
      double lo = INFINITY, hi = -INFINITY;
      for (std::size_t i = 0; i < count; ++i) {
        if (degree[i] == ymax) {
          lo = std::min(lo, terms[i].params[0]);
          hi = std::max(hi, terms[i].params[0]);
        }
      }
      if (method == Defuzzifier::kSmallestOfMaximum) return lo;
      if (method == Defuzzifier::kLargestOfMaximum) return hi;
      return 0.5 * (lo + hi);
    }
    default:  // COGS, and COG on singletons
      return num / den;
  }
}

}  // namespace frameplan::fuzzy::internal
