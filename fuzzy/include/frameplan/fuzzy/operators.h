// The operators of Mamdani inference: t-norms (AND, implication), s-norms (OR,
// aggregation), hedges, and the defuzzification methods, with their FCL names.
//
// The formulas are fuzzylite 6's, so that a knowledge base means the same in both. The
// compute functions are inline: the engine calls them in its inner loops through a switch,
// never through a virtual call.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string_view>

namespace frameplan::fuzzy {

enum class TNorm : std::uint8_t {
  kMinimum,            // MIN
  kAlgebraicProduct,   // PROD
  kBoundedDifference,  // BDIF
  kDrasticProduct,     // DPROD
  kEinsteinProduct,    // EPROD
  kHamacherProduct,    // HPROD
  kNilpotentMinimum,   // NMIN
};

enum class SNorm : std::uint8_t {
  kMaximum,           // MAX
  kAlgebraicSum,      // ASUM
  kBoundedSum,        // BSUM
  kDrasticSum,        // DSUM
  kEinsteinSum,       // ESUM
  kHamacherSum,       // HSUM
  kNilpotentMaximum,  // NMAX
  kNormalizedSum,     // NSUM
  kUnboundedSum,      // UMAX (fuzzylite's FCL name for the unbounded sum a + b)
};

// Linguistic hedges, applied to a membership value. kNot is 1 - x: fuzzylite writes
// "x is not a", the standard "NOT x IS a"; both read as this hedge.
enum class Hedge : std::uint8_t { kNot, kVery, kSomewhat, kExtremely, kSeldom };

enum class Defuzzifier : std::uint8_t {
  kCentroid,           // COG
  kBisector,           // COA
  kMeanOfMaximum,      // MM (fuzzylite: the middle of the first plateau of maxima)
  kSmallestOfMaximum,  // LM (the standard's "left-most maximum")
  kLargestOfMaximum,   // RM (the standard's "right-most maximum")
  kWeightedAverage,    // COGS: centre of gravity of singletons
  kWeightedSum,        // COGSS (fuzzylite's name): sum of singleton * degree
};

inline constexpr int kTNormCount = 7;
inline constexpr int kSNormCount = 9;
inline constexpr int kDefuzzifierCount = 7;

std::string_view fcl_name(TNorm norm);
std::string_view fcl_name(SNorm norm);
std::string_view fcl_name(Hedge hedge);  // "not", "very", ...
std::string_view fcl_name(Defuzzifier method);
// fuzzylite's class names (Minimum, AlgebraicSum, Centroid, ...), as FLL writes them.
std::string_view fuzzylite_name(TNorm norm);
std::string_view fuzzylite_name(SNorm norm);
std::string_view fuzzylite_name(Defuzzifier method);

// Accept the FCL abbreviation (MIN, PROD, ...), fuzzylite's class name (Minimum,
// AlgebraicProduct, ...) and the standard's long forms; case-insensitive.
std::optional<TNorm> parse_tnorm(std::string_view name);
std::optional<SNorm> parse_snorm(std::string_view name);
std::optional<Hedge> parse_hedge(std::string_view name);
std::optional<Defuzzifier> parse_defuzzifier(std::string_view name);

inline double compute(TNorm norm, double a, double b) {
  switch (norm) {
    case TNorm::kMinimum: return std::min(a, b);
    case TNorm::kAlgebraicProduct: return a * b;
    case TNorm::kBoundedDifference: return std::max(0.0, a + b - 1.0);
    case TNorm::kDrasticProduct: return std::max(a, b) == 1.0 ? std::min(a, b) : 0.0;
    case TNorm::kEinsteinProduct: return (a * b) / (2.0 - (a + b - a * b));
    case TNorm::kHamacherProduct: {
      const double d = a + b - a * b;
      return d == 0.0 ? 0.0 : (a * b) / d;
    }
    case TNorm::kNilpotentMinimum: return a + b > 1.0 ? std::min(a, b) : 0.0;
  }
  return 0.0;
}

inline double compute(SNorm norm, double a, double b) {
  switch (norm) {
    case SNorm::kMaximum: return std::max(a, b);
    case SNorm::kAlgebraicSum: return a + b - a * b;
    case SNorm::kBoundedSum: return std::min(1.0, a + b);
    case SNorm::kDrasticSum: return std::min(a, b) == 0.0 ? std::max(a, b) : 1.0;
    case SNorm::kEinsteinSum: return (a + b) / (1.0 + a * b);
    case SNorm::kHamacherSum: {
      // (a + b - 2ab) / (1 - ab), written as 1 - (1 - a)(1 - b) / (1 - ab): the direct
      // form cancels catastrophically as a or b approaches 1.
      const double d = 1.0 - a * b;
      return d == 0.0 ? 1.0 : 1.0 - (1.0 - a) * (1.0 - b) / d;
    }
    case SNorm::kNilpotentMaximum: return a + b < 1.0 ? std::max(a, b) : 1.0;
    case SNorm::kNormalizedSum: return (a + b) / std::max(1.0, a + b);
    case SNorm::kUnboundedSum: return a + b;
  }
  return 0.0;
}

double apply_hedge(Hedge hedge, double x);

}  // namespace frameplan::fuzzy
