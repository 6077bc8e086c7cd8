// Linguistic terms: the membership functions of a linguistic variable.
//
// Every shape fuzzylite 6 writes into FCL is here, with fuzzylite's parameter order and
// formulas (so an FCL file means the same in both), plus the IEC 61131-7 point lists
// (kDiscrete: (x, y) pairs, linear in between, flat outside the first and last point, as
// both the standard and fuzzylite read them) and singletons (kSingleton: one position; in
// an output it is a COGS singleton, in an input its membership is 1 exactly at the
// position and 0 elsewhere).
//
// Every shape takes an optional height (the trailing extra parameter fuzzylite writes when
// it is not 1): the membership is height times the unit shape.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "frameplan/fuzzy/errors.h"

namespace frameplan::fuzzy {

enum class TermShape : std::uint8_t {
  kTriangle,           // a b c            (a <= b <= c; a may be -inf, c +inf)
  kTrapezoid,          // a b c d          (a <= b <= c <= d)
  kRectangle,          // start end        (start <= end)
  kRamp,               // start end        (rising if start < end, falling if start > end)
  kGaussian,           // mean sd          (sd > 0)
  kGaussianProduct,    // meanA sdA meanB sdB
  kBell,               // center width slope
  kSigmoid,            // inflection slope
  kSigmoidDifference,  // left rising falling right
  kSigmoidProduct,     // left rising falling right
  kSShape,             // start end        (start <= end)
  kZShape,             // start end        (start <= end)
  kPiShape,            // bottomLeft topLeft topRight bottomRight (non-decreasing)
  kCosine,             // center width     (width > 0)
  kConcave,            // inflection end
  kSpike,              // center width     (width > 0)
  kDiscrete,           // x0 y0 x1 y1 ...  (x non-decreasing, 0 <= y <= 1)
  kSingleton,          // position
};

inline constexpr int kTermShapeCount = 18;

// fuzzylite's class name ("Triangle", "SigmoidDifference", ...); kDiscrete is "Discrete"
// and kSingleton "Singleton" (neither is written with a name in FCL).
std::string_view shape_name(TermShape shape);

// The number of parameters a shape takes, not counting the optional height; -1 for
// kDiscrete (an even number of at least 2).
int shape_parameter_count(TermShape shape);

// Piecewise-linear shapes: the exact defuzzifiers apply to them.
bool is_piecewise_linear(TermShape shape);

// Looks up a named shape as fuzzylite writes it (case-insensitive) or as jFuzzyLogic
// writes it (trian, trape, gauss, gbell, sigm). `reorder` receives, for jFuzzyLogic names
// whose parameter order differs, the index of the written parameter that goes in each of
// fuzzylite's positions (empty when the order is the same).
std::optional<TermShape> shape_from_name(std::string_view name, std::vector<int>* reorder);

struct Term {
  std::string name;
  TermShape shape = TermShape::kTriangle;
  std::vector<double> parameters;
  double height = 1.0;
  SourceLocation location;
};

// What is wrong with a term's parameters (count, order, signs, finiteness), or empty.
std::string check_term(const Term& term);

// The membership of x, by fuzzylite 6's formulas (without its 1e-6 comparison slack).
double membership(TermShape shape, const double* parameters, std::size_t count,
                  double height, double x);
inline double membership(const Term& term, double x) {
  return membership(term.shape, term.parameters.data(), term.parameters.size(), term.height,
                    x);
}

// For a piecewise-linear shape: its vertices in x order, (x0, y0, x1, y1, ...), flat
// outside the first and last vertex; a jump is two vertices at the same x. x may be
// infinite (a shoulder). Empty for other shapes.
std::vector<double> term_vertices(const Term& term);

}  // namespace frameplan::fuzzy
