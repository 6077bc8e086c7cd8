// The exact defuzzifiers: the aggregated shape of piecewise-linear terms (MIN or PROD
// implication; MAX, UMAX, BSUM or NSUM aggregation) is itself piecewise linear. One sweep
// over its breakpoints (the terms' vertices, the clip crossings, the crossings of terms on
// the upper envelope, where a sum reaches 1) hands each linear piece to a visitor; area,
// moment, bisector and maxima are closed forms on the pieces. Also the clipped vertex
// lines' values (poly_value_*) and the traced shape of explanations.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "compiled.h"
#include "defuzzify_methods.h"

namespace frameplan::fuzzy::internal {
namespace {
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// The clip crossings (MIN) of the active terms inside the range, sorted, into
// candidates_x; every term's vertex cursor reset. Returns how many.
[[gnu::always_inline]] inline std::size_t clip_crossings(const OutputShape& s, Scratch& w) {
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
  return nc;
}

// The sweep's events: the range's ends, the output's static vertices and the clip
// crossings merged, into events. Returns how many.
[[gnu::always_inline]] inline std::size_t merge_events(const OutputShape& s, Scratch& w, std::size_t nc) {
  const double* cross = w.candidates_x.data();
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
  return ne;
}

// The lines of the active terms that are not zero on [a, b], compacted into line_l (at a)
// and line_r (at b), implied and clamped at 0. Returns how many.
[[gnu::always_inline]] inline std::size_t live_lines(const OutputShape& s, Scratch& w, double a, double b) {
  double* ll = w.line_l.data();
  double* lr = w.line_r.data();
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
  return live;
}

// Sum-like aggregation on [a, b]: the lines' sum, bounded at 1 (split where it reaches 1)
// unless unbounded. False when the visitor stops the sweep.
template <typename Visit>
[[gnu::always_inline]] inline bool visit_sum(const OutputShape& s, const double* ll, const double* lr,
                                             std::size_t live, double a, double b, Visit& visit) {
  double L = 0.0, R = 0.0;
  for (std::size_t k = 0; k < live; ++k) {
    L += ll[k];
    R += lr[k];
  }
  if (s.aggregation == SNorm::kUnboundedSum) {
    if (!visit(a, b, L, R)) return false;
  } else if ((L - 1.0) * (R - 1.0) < 0.0) {
    const double xm = std::clamp(a + (1.0 - L) * (b - a) / (R - L), a, b);
    if (!visit(a, xm, std::min(L, 1.0), 1.0)) return false;
    if (!visit(xm, b, 1.0, std::min(R, 1.0))) return false;
  } else {
    if (!visit(a, b, std::min(L, 1.0), std::min(R, 1.0))) return false;
  }
  return true;
}

// MAX on [a, b]: the upper envelope of the lines, in t = x - a. Lines that are zero on the
// whole interval cannot be on it; usually one or two remain. Each step moves to a line of
// strictly greater slope, so there are at most count steps. False when the visitor stops.
template <typename Visit>
[[gnu::always_inline]] inline bool visit_envelope(Scratch& w, const double* ll, const double* lr, std::size_t live,
                                                  double a, double b, Visit& visit) {
  const double width = b - a;
  double* sl = w.line_s.data();
  const std::size_t n = live;
  if (n <= 1) {
    return visit(a, b, n == 1 ? ll[0] : 0.0, n == 1 ? lr[0] : 0.0);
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
      if (!visit(x_start, x_end, std::max(vc0, 0.0), std::max(v_end, 0.0))) return false;
    }
    if (next == cur) break;
    t0 = t_next;
    cur = next;
  }
  return true;
}

// Calls visit(a, b, ya, yb) for each linear piece of the aggregated shape, in x order,
// covering [minimum, maximum]; stops early when visit returns false.
template <typename Visit>
void sweep_linear(const OutputShape& s, Scratch& w, Visit&& visit) {
  const std::size_t nc = clip_crossings(s, w);
  const std::size_t ne = merge_events(s, w, nc);
  const double* ev = w.events.data();
  const double* ll = w.line_l.data();
  const double* lr = w.line_r.data();
  for (std::size_t i = 0; i + 1 < ne; ++i) {
    const double a = ev[i], b = ev[i + 1];
    if (!(b > a)) continue;
    const std::size_t live = live_lines(s, w, a, b);
    if (sum_like(s.aggregation)) {
      if (!visit_sum(s, ll, lr, live, a, b, visit)) return;
      continue;
    }
    if (!visit_envelope(w, ll, lr, live, a, b, visit)) return;
  }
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

}  // namespace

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
