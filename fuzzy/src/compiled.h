// Internal: the compiled, flat form of a knowledge base's output side, and the
// defuzzifiers that work on it. Hot data only: no strings, no virtual calls, no allocation
// (all buffers are sized when the engine is compiled).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "frameplan/fuzzy/operators.h"
#include "frameplan/fuzzy/terms.h"

namespace frameplan::fuzzy::internal {

struct CompiledTerm {       // 64 bytes
  const double* params;     // into Impl::params_ (stable after compile)
  std::uint32_t param_count;
  TermShape shape;
  std::uint8_t pad[3];
  double height;
  // Piecewise-linear shapes: vertices clipped to the variable's range, first at the
  // range's minimum and last at its maximum (into poly_x/poly_y).
  std::uint32_t poly_begin;
  std::uint32_t poly_count;
  // A zero-width spike (Triangle a == b == c, ...): its position, else nan. Its area is
  // zero, so a shape made only of such spikes is defuzzified as singletons.
  double spike_at;
  // Piecewise-linear shapes: outside (support_lo, support_hi) the membership is 0 (the
  // whole range when it is not).
  double support_lo;
  double support_hi;
};

// The common shapes inline (the same formulas as membership()), the rest through it.
[[gnu::always_inline]] inline double term_membership(const CompiledTerm& t, double x) {
  const double* p = t.params;
  if (t.shape == TermShape::kTriangle && std::isfinite(p[0]) && std::isfinite(p[2]) && !std::isnan(x)) {
    if (x < p[0] || x > p[2]) return 0.0;
    if (x == p[1]) return t.height;
    return x < p[1] ? t.height * (x - p[0]) / (p[1] - p[0]) : t.height * (p[2] - x) / (p[2] - p[1]);
  }
  if (t.shape == TermShape::kDiscrete && t.param_count <= 16 && !std::isnan(x)) {
    const std::uint32_t n = t.param_count;
    if (x <= p[0]) return t.height * p[1];
    if (x >= p[n - 2]) return t.height * p[n - 1];
    std::uint32_t i = 2;
    while (p[i] <= x) i += 2;  // p[i - 2] <= x < p[i]
    return t.height * (p[i - 1] + (p[i + 1] - p[i - 1]) * (x - p[i - 2]) / (p[i] - p[i - 2]));
  }
  return membership(t.shape, t.params, t.param_count, t.height, x);
}

// One activated term of an output: a rule (or, with MAX aggregation, the strongest of the
// rules) concluding "output IS term" with a firing degree.
struct ActiveTerm {
  std::uint32_t term;  // index into the terms array
  TNorm implication;
  double degree;
};

// Buffers the defuzzifiers use, sized at compile time.
struct Scratch {
  std::vector<double> events;
  std::vector<std::uint32_t> cursors;
  std::vector<double> candidates_x;
  std::vector<double> candidates_y;
  std::vector<double> line_l;
  std::vector<double> line_r;
  std::vector<double> line_s;
  // table_centroid: per-interval lines (l, r, clip level), the clipped lines on one part
  // of an interval (gl, gr), split points.
  std::vector<double> tab_l;
  std::vector<double> tab_r;
  std::vector<double> tab_d;
  std::vector<double> tab_gl;
  std::vector<double> tab_gr;
  std::vector<double> tab_u;
  std::vector<double> tab_p;
};

// The common case compiled to a table: the centroid of MAX-aggregated, MIN-implied
// piecewise-linear terms. The output's range is cut at every vertex of its terms (sorted
// once, when compiling); on each of these intervals every term is one line, stored by its
// values at the interval's ends (one-sided at jumps), only where it is not zero.
struct CentroidEntry {
  std::uint32_t term;  // global term index (into the degrees)
  std::uint32_t pad;
  double yl;  // value at the interval's left end (from the right)
  double yr;  // value at its right end (from the left)
};

struct CentroidTable {
  const double* breakpoints;         // count + 1: the range's minimum, the vertices, its maximum
  const std::uint32_t* entry_begin;  // count + 1, into entries
  const CentroidEntry* entries;
  std::size_t count;  // intervals
};

// The exact centroid of x -> max_t min(line_t(x), degree[t]) over the table, by closed-form
// integration of its linear pieces. nan when the area is zero (the caller falls back to the
// general path, which knows about zero-width spikes). Scratch: tab_* sized for the widest
// interval (max_entries lines, max_entries^2 + 2 split points).
double table_centroid(const CentroidTable& table, const double* degree, Scratch& scratch);

// The value of a clipped vertex list (x non-decreasing) at x in [px[0], px[n - 1]], from
// the right (the last vertex at a jump) or from the left (the first).
double poly_value_right(const double* px, const double* py, std::uint32_t n, double x);
double poly_value_left(const double* px, const double* py, std::uint32_t n, double x);

struct OutputShape {
  const CompiledTerm* terms;
  const double* poly_x;
  const double* poly_y;
  const double* poly_slope;  // slope of the segment starting at each vertex (0 for jumps)
  const ActiveTerm* active;
  std::size_t count;
  SNorm aggregation;
  double minimum;
  double maximum;
  // The sorted, distinct vertices of all the output's terms strictly inside the range
  // (computed once at compile time); the exact sweep adds only the clip crossings.
  const double* vertices = nullptr;
  std::size_t vertex_count = 0;
};

enum class Method : std::uint8_t { kExact, kAdaptive, kSampled };

// Whether the exact breakpoint integration applies: piecewise-linear terms, MIN or PROD
// implication, MAX, UMAX, BSUM or NSUM aggregation (for non-negative values NSUM and BSUM
// are both min(1, a + b)).
bool exact_applies(const OutputShape& shape);

// The aggregated membership at x.
double aggregated(const OutputShape& shape, double x);

// Defuzzify a shaped output. Returns nan when the shape is empty (all zero).
// `exact` is exact_applies(shape) (the engine knows it when compiling).
double defuzzify_shape(const OutputShape& shape, Defuzzifier method, Method how, bool exact,
                       int resolution, double tolerance, Scratch& scratch);

// Defuzzify singleton terms: degree[i] is the aggregated degree of the terms' singletons.
double defuzzify_singletons(const CompiledTerm* terms, const double* degree, std::size_t count,
                            Defuzzifier method);

// The aggregated shape as (x, membership) points: its exact vertices when exact_applies,
// else `samples` evenly spaced samples (for explanations).
std::vector<std::pair<double, double>> trace_shape(const OutputShape& shape, int samples,
                                                   Scratch& scratch);

// Samples of the grid the adaptive maxima search starts from.
inline constexpr std::size_t kAdaptiveGrid = 1024;

}  // namespace frameplan::fuzzy::internal
