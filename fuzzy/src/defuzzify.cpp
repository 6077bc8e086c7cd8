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
#include <algorithm>
#include <cmath>
#include <limits>

#include "compiled.h"

namespace frameplan::fuzzy::internal {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kFuzzyliteEpsilon = 1e-6;  // fl::fuzzylite::macheps()

bool sum_like(SNorm s) {
  return s == SNorm::kUnboundedSum || s == SNorm::kBoundedSum || s == SNorm::kNormalizedSum;
}

double implicate(TNorm implication, double mu, double degree) {
  return compute(implication, mu, degree);
}

// Calls visit(a, b, ya, yb) for each linear piece of the aggregated shape, in x order,
// covering [minimum, maximum]; stops early when visit returns false.
template <typename Visit>
void sweep_linear(const OutputShape& s, Scratch& w, Visit&& visit) {
  // Clip crossings (MIN), sorted; then merged with the output's static vertices.
  double* cross = w.candidates_x.data();
  std::size_t nc = 0;
  for (std::size_t k = 0; k < s.count; ++k) {
    const ActiveTerm& at = s.active[k];
    w.cursors[k] = 0;
    if (at.implication != TNorm::kMinimum) continue;
    const CompiledTerm& t = s.terms[at.term];
    const double* px = s.poly_x + t.poly_begin;
    const double* py = s.poly_y + t.poly_begin;
    const double d = at.degree;
    for (std::uint32_t j = 0; j + 1 < t.poly_count; ++j) {
      if (px[j + 1] > px[j] && (py[j] - d) * (py[j + 1] - d) < 0.0) {
        const double xc = px[j] + (d - py[j]) * (px[j + 1] - px[j]) / (py[j + 1] - py[j]);
        if (xc > s.minimum && xc < s.maximum) cross[nc++] = xc;
      }
    }
  }
  for (std::size_t i = 1; i < nc; ++i) {  // insertion sort: a handful of values
    const double v = cross[i];
    std::size_t j = i;
    while (j > 0 && cross[j - 1] > v) {
      cross[j] = cross[j - 1];
      --j;
    }
    cross[j] = v;
  }
  double* ev = w.events.data();
  std::size_t ne = 0;
  ev[ne++] = s.minimum;
  {
    std::size_t i = 0, j = 0;
    while (i < s.vertex_count || j < nc) {
      if (j == nc || (i < s.vertex_count && s.vertices[i] <= cross[j])) ev[ne++] = s.vertices[i++];
      else ev[ne++] = cross[j++];
    }
  }
  ev[ne++] = s.maximum;
  double* ll = w.line_l.data();
  double* lr = w.line_r.data();
  for (std::size_t i = 0; i + 1 < ne; ++i) {
    const double a = ev[i], b = ev[i + 1];
    if (!(b > a)) continue;
    // The lines of the active terms that are not zero on [a, b], compacted.
    std::size_t live = 0;
    for (std::size_t k = 0; k < s.count; ++k) {
      const ActiveTerm& at = s.active[k];
      const CompiledTerm& t = s.terms[at.term];
      if (b <= t.support_lo || a >= t.support_hi) continue;  // zero here
      const double* px = s.poly_x + t.poly_begin;
      const double* py = s.poly_y + t.poly_begin;
      const std::uint32_t n = t.poly_count;
      std::uint32_t c = w.cursors[k];
      while (c < n && px[c] <= a) ++c;
      w.cursors[k] = c;
      double l, r;
      if (c == 0) {
        l = r = py[0];
      } else if (c == n) {
        l = r = py[n - 1];
      } else {
        const double x0 = px[c - 1], slope = s.poly_slope[t.poly_begin + c - 1];
        l = py[c - 1] + slope * (a - x0);
        r = py[c - 1] + slope * (b - x0);
      }
      if (at.implication == TNorm::kMinimum) {
        l = std::min(l, at.degree);
        r = std::min(r, at.degree);
      } else {
        l *= at.degree;
        r *= at.degree;
      }
      if (l <= 0.0 && r <= 0.0) continue;
      ll[live] = std::max(l, 0.0);
      lr[live] = std::max(r, 0.0);
      ++live;
    }
    if (sum_like(s.aggregation)) {
      double L = 0.0, R = 0.0;
      for (std::size_t k = 0; k < live; ++k) {
        L += ll[k];
        R += lr[k];
      }
      if (s.aggregation == SNorm::kUnboundedSum) {
        if (!visit(a, b, L, R)) return;
      } else if ((L - 1.0) * (R - 1.0) < 0.0) {
        const double xm = std::clamp(a + (1.0 - L) * (b - a) / (R - L), a, b);
        if (!visit(a, xm, std::min(L, 1.0), 1.0)) return;
        if (!visit(xm, b, 1.0, std::min(R, 1.0))) return;
      } else {
        if (!visit(a, b, std::min(L, 1.0), std::min(R, 1.0))) return;
      }
      continue;
    }
    // MAX: the upper envelope of the lines, in t = x - a. Lines that are zero on the whole
    // interval cannot be on it; usually one or two remain. Each step moves to a line of
    // strictly greater slope, so there are at most count steps.
    const double width = b - a;
    double* sl = w.line_s.data();
    const std::size_t n = live;
    if (n <= 1) {
      if (!visit(a, b, n == 1 ? ll[0] : 0.0, n == 1 ? lr[0] : 0.0)) return;
      continue;
    }
    for (std::size_t k = 0; k < n; ++k) sl[k] = (lr[k] - ll[k]) / width;
    double t0 = 0.0;
    std::size_t cur = 0;
    for (std::size_t k = 1; k < n; ++k) {
      if (ll[k] > ll[cur] || (ll[k] == ll[cur] && sl[k] > sl[cur])) cur = k;
    }
    for (;;) {
      const double sc = sl[cur];
      const double vc0 = ll[cur] + sc * t0;
      double t_next = width;
      std::size_t next = cur;
      for (std::size_t k = 0; k < n; ++k) {
        if (!(sl[k] > sc)) continue;
        const double tc = (ll[cur] - ll[k]) / (sl[k] - sc);
        if (tc > t0 && tc < t_next) {
          t_next = tc;
          next = k;
        }
      }
      const double x_start = a + t0;
      const double x_end = next == cur ? b : a + t_next;
      const double v_end = next == cur ? lr[cur] : ll[cur] + sc * t_next;
      if (x_end > x_start) {
        if (!visit(x_start, x_end, std::max(vc0, 0.0), std::max(v_end, 0.0))) return;
      }
      if (next == cur) break;
      t0 = t_next;
      cur = next;
    }
  }
}

struct Moments {
  double area = 0.0;
  double moment = 0.0;  // about the range's minimum
};

Moments linear_moments(const OutputShape& s, Scratch& w) {
  Moments m;
  const double lo = s.minimum;
  sweep_linear(s, w, [&](double a, double b, double ya, double yb) {
    const double h = b - a, ua = a - lo, ub = b - lo;
    m.area += 0.5 * (ya + yb) * h;
    m.moment += h / 6.0 * (ya * (2.0 * ua + ub) + yb * (ua + 2.0 * ub));
    return true;
  });
  return m;
}

// The offset t in [0, h] where the area under the line from ya to yb reaches r.
double linear_area_inverse(double ya, double yb, double h, double r) {
  if (r <= 0.0) return 0.0;
  const double k = (yb - ya) / h;
  const double disc = std::max(0.0, ya * ya + 2.0 * k * r);
  const double den = ya + std::sqrt(disc);
  if (!(den > 0.0)) return h;
  return std::clamp(2.0 * r / den, 0.0, h);
}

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

enum class Maximum { kMean, kSmallest, kLargest };

double linear_maximum(const OutputShape& s, Scratch& w, Maximum which) {
  double ymax = 0.0;
  sweep_linear(s, w, [&](double, double, double ya, double yb) {
    ymax = std::max(ymax, std::max(ya, yb));
    return true;
  });
  if (!(ymax > 0.0)) return spikes_centroid(s);
  const double thr = ymax * (1.0 - 1e-12);
  double start = kNan, end = kNan, last = kNan;
  int state = 0;  // 0: before the first plateau, 1: in it, 2: after it
  sweep_linear(s, w, [&](double a, double b, double ya, double yb) {
    const bool ha = ya >= thr, hb = yb >= thr;
    if (hb) last = b; else if (ha) last = a;
    if (state == 0) {
      if (ha) {
        start = a;
        end = hb ? b : a;
        state = hb ? 1 : 2;
      } else if (hb) {
        start = end = b;
        state = 1;
      }
    } else if (state == 1) {
      if (ha && hb) end = b; else state = 2;
    }
    return which == Maximum::kLargest || state != 2;
  });
  switch (which) {
    case Maximum::kSmallest: return start;
    case Maximum::kLargest: return last;
    case Maximum::kMean: return 0.5 * (start + end);
  }
  return kNan;
}

double linear_bisector(const OutputShape& s, Scratch& w) {
  const Moments m = linear_moments(s, w);
  if (!(m.area > 0.0)) return spikes_centroid(s);
  const double target = 0.5 * m.area;
  double cum = 0.0, result = kNan;
  sweep_linear(s, w, [&](double a, double b, double ya, double yb) {
    const double piece = 0.5 * (ya + yb) * (b - a);
    if (cum + piece >= target) {
      result = a + linear_area_inverse(ya, yb, b - a, target - cum);
      return false;
    }
    cum += piece;
    return true;
  });
  return std::isnan(result) ? s.maximum : result;
}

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

// ---- Tabulated centroid (MAX of MIN-clipped lines) ------------------------------------

struct Accumulator {
  double lo;
  double area2 = 0.0;    // twice the area
  double moment6 = 0.0;  // six times the moment about lo

  [[gnu::always_inline]] void piece(double a, double b, double ya, double yb) {
    const double h = b - a, ua = a - lo, ub = b - lo;
    area2 += (ya + yb) * h;
    moment6 += h * (ya * (2.0 * ua + ub) + yb * (ua + 2.0 * ub));
  }
};

// One line from l (at a) to r (at b), clipped at d.
[[gnu::always_inline]] inline void clipped_line(Accumulator& acc, double a, double b, double l, double r, double d) {
  if (l <= d && r <= d) {
    acc.piece(a, b, l, r);
  } else if (l >= d && r >= d) {
    acc.piece(a, b, d, d);
  } else {
    const double xm = std::clamp(a + (d - l) / (r - l) * (b - a), a, b);
    acc.piece(a, xm, std::min(l, d), d);
    acc.piece(xm, b, d, std::min(r, d));
  }
}

// The upper envelope of n >= 1 lines from gl[k] (at a) to gr[k] (at b). With more than two
// lines, the envelope's kinks are among the pairwise crossings (at most n (n - 1) / 2).
[[gnu::always_inline]] inline void two_line_max(Accumulator& acc, double a, double b, double l0, double r0, double l1,
                                                double r1) {
  const double dl = l0 - l1, dr = r0 - r1;
  if (dl * dr < 0.0) {
    const double s = dl / (dl - dr);
    const double xm = std::clamp(a + s * (b - a), a, b);
    const double ym = std::max(l0 + (r0 - l0) * s, l1 + (r1 - l1) * s);
    acc.piece(a, xm, std::max(l0, l1), ym);
    acc.piece(xm, b, ym, std::max(r0, r1));
  } else {
    acc.piece(a, b, std::max(l0, l1), std::max(r0, r1));
  }
}

void envelope(Accumulator& acc, double a, double b, const double* gl, const double* gr, std::size_t n,
              double* points) {
  if (n == 1) {
    acc.piece(a, b, gl[0], gr[0]);
    return;
  }
  if (n == 2) {
    two_line_max(acc, a, b, gl[0], gr[0], gl[1], gr[1]);
    return;
  }
  std::size_t np = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double dl = gl[i] - gl[j], dr = gr[i] - gr[j];
      if (dl * dr < 0.0) points[np++] = dl / (dl - dr);
    }
  }
  std::sort(points, points + np);
  const auto at = [&](double s) {
    double y = 0.0;
    for (std::size_t k = 0; k < n; ++k) y = std::max(y, gl[k] + (gr[k] - gl[k]) * s);
    return y;
  };
  double x0 = a, y0 = 0.0;
  for (std::size_t k = 0; k < n; ++k) y0 = std::max(y0, gl[k]);
  for (std::size_t p = 0; p < np; ++p) {
    const double x1 = std::clamp(a + points[p] * (b - a), a, b), y1 = at(points[p]);
    acc.piece(x0, x1, y0, y1);
    x0 = x1;
    y0 = y1;
  }
  double yb = 0.0;
  for (std::size_t k = 0; k < n; ++k) yb = std::max(yb, gr[k]);
  acc.piece(x0, b, y0, yb);
}

// Two lines from l0, l1 (at a) to r0, r1 (at b), clipped at d0, d1: the maximum of the two.
[[gnu::always_inline]] inline void two_clipped_lines(Accumulator& acc, double a, double b, double l0, double r0,
                                                     double d0, double l1, double r1, double d1) {
  double u[4] = {0.0, 0.0, 0.0, 1.0};
  std::size_t nu = 1;
  if ((l0 - d0) * (r0 - d0) < 0.0) u[nu++] = (d0 - l0) / (r0 - l0);
  if ((l1 - d1) * (r1 - d1) < 0.0) u[nu++] = (d1 - l1) / (r1 - l1);
  if (nu == 3 && u[2] < u[1]) std::swap(u[1], u[2]);
  u[nu++] = 1.0;
  const double w = b - a;
  double x0 = a;
  for (std::size_t p = 0; p + 1 < nu; ++p) {
    const double u0 = u[p], u1 = u[p + 1];
    const double x1 = p + 2 == nu ? b : std::clamp(a + u1 * w, a, b);
    if (u1 > u0) {
      two_line_max(acc, x0, x1, std::min(l0 + (r0 - l0) * u0, d0), std::min(l0 + (r0 - l0) * u1, d0),
                   std::min(l1 + (r1 - l1) * u0, d1), std::min(l1 + (r1 - l1) * u1, d1));
    }
    x0 = x1;
  }
}


}  // namespace

double poly_value_right(const double* px, const double* py, std::uint32_t n, double x) {
  std::uint32_t j = 0;
  while (j + 1 < n && px[j + 1] <= x) ++j;  // the last vertex at or before x
  if (j + 1 == n || px[j] == x) return py[j];
  return py[j] + (py[j + 1] - py[j]) * (x - px[j]) / (px[j + 1] - px[j]);
}

double poly_value_left(const double* px, const double* py, std::uint32_t n, double x) {
  std::uint32_t j = 0;
  while (j < n && px[j] < x) ++j;  // the first vertex at or after x
  if (j == n) return py[n - 1];
  if (j == 0 || px[j] == x) return py[j];
  return py[j - 1] + (py[j] - py[j - 1]) * (x - px[j - 1]) / (px[j] - px[j - 1]);
}

double table_centroid(const CentroidTable& t, const double* degree, Scratch& w) {
  const double* bp = t.breakpoints;
  Accumulator acc{bp[0]};
  double* L = w.tab_l.data();
  double* R = w.tab_r.data();
  double* D = w.tab_d.data();
  double* U = w.tab_u.data();
  double* gl = w.tab_gl.data();
  double* gr = w.tab_gr.data();
  double* points = w.tab_p.data();
  for (std::size_t j = 0; j < t.count; ++j) {
    std::size_t n = 0;
    for (std::uint32_t e = t.entry_begin[j]; e < t.entry_begin[j + 1]; ++e) {
      const CentroidEntry& ce = t.entries[e];
      const double d = degree[ce.term];
      L[n] = ce.yl;
      R[n] = ce.yr;
      D[n] = d;
      n += d > 0.0 ? 1 : 0;
    }
    if (n == 0) continue;
    const double a = bp[j], b = bp[j + 1];
    if (n == 1) {
      clipped_line(acc, a, b, L[0], R[0], D[0]);
      continue;
    }
    if (n == 2) {
      two_clipped_lines(acc, a, b, L[0], R[0], D[0], L[1], R[1], D[1]);
      continue;
    }
    // Split where a line crosses its clip level: on each part every clipped line is a line.
    std::size_t nu = 0;
    U[nu++] = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      if ((L[k] - D[k]) * (R[k] - D[k]) < 0.0) {
        const double u = (D[k] - L[k]) / (R[k] - L[k]);
        std::size_t i = nu++;
        while (i > 1 && U[i - 1] > u) {
          U[i] = U[i - 1];
          --i;
        }
        U[i] = u;
      }
    }
    U[nu++] = 1.0;
    for (std::size_t p = 0; p + 1 < nu; ++p) {
      const double u0 = U[p], u1 = U[p + 1];
      if (!(u1 > u0)) continue;
      for (std::size_t k = 0; k < n; ++k) {
        gl[k] = std::min(L[k] + (R[k] - L[k]) * u0, D[k]);
        gr[k] = std::min(L[k] + (R[k] - L[k]) * u1, D[k]);
      }
      const double x0 = p == 0 ? a : std::clamp(a + u0 * (b - a), a, b);
      const double x1 = p + 2 == nu ? b : std::clamp(a + u1 * (b - a), a, b);
      envelope(acc, x0, x1, gl, gr, n, points);
    }
  }
  return acc.area2 > 0.0 ? bp[0] + acc.moment6 / (3.0 * acc.area2) : kNan;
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

std::vector<std::pair<double, double>> trace_shape(const OutputShape& s, int samples, Scratch& w) {
  std::vector<std::pair<double, double>> points;
  if (exact_applies(s)) {
    sweep_linear(s, w, [&](double a, double b, double ya, double yb) {
      if (points.empty() || points.back().first != a || points.back().second != ya)
        points.emplace_back(a, ya);
      points.emplace_back(b, yb);
      return true;
    });
    return points;
  }
  const int n = std::max(samples, 2);
  for (int i = 0; i < n; ++i) {
    const double x = s.minimum + (s.maximum - s.minimum) * i / (n - 1);
    points.emplace_back(x, aggregated(s, x));
  }
  return points;
}

}  // namespace frameplan::fuzzy::internal
