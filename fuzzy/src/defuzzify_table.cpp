// The tabulated centroid of the engine's fast outputs: the MAX of MIN-clipped
// piecewise-linear terms over a table compiled once (compiled.h CentroidTable), integrated
// in closed form interval by interval, with the one- and two-line cases unrolled.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>

#include "compiled.h"

namespace frameplan::fuzzy::internal {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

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

}  // namespace frameplan::fuzzy::internal
