#include "frameplan/fuzzy/operators.h"

#include <array>
#include <cctype>
#include <cmath>

#include "text.h"

namespace frameplan::fuzzy {
namespace {

struct Names {
  std::string_view fcl;
  std::string_view fuzzylite;
  std::string_view other;
};

constexpr std::array<Names, kTNormCount> kTNormNames = {{
    {"MIN", "Minimum", "MINIMUM"},
    {"PROD", "AlgebraicProduct", "PRODUCT"},
    {"BDIF", "BoundedDifference", "BOUNDED_DIFFERENCE"},
    {"DPROD", "DrasticProduct", "DRASTIC_PRODUCT"},
    {"EPROD", "EinsteinProduct", "EINSTEIN_PRODUCT"},
    {"HPROD", "HamacherProduct", "HAMACHER_PRODUCT"},
    {"NMIN", "NilpotentMinimum", "NILPOTENT_MINIMUM"},
}};

constexpr std::array<Names, kSNormCount> kSNormNames = {{
    {"MAX", "Maximum", "MAXIMUM"},
    {"ASUM", "AlgebraicSum", "PROBOR"},
    {"BSUM", "BoundedSum", "BOUNDED_SUM"},
    {"DSUM", "DrasticSum", "DRASTIC_SUM"},
    {"ESUM", "EinsteinSum", "EINSTEIN_SUM"},
    {"HSUM", "HamacherSum", "HAMACHER_SUM"},
    {"NMAX", "NilpotentMaximum", "NILPOTENT_MAXIMUM"},
    {"NSUM", "NormalizedSum", "NORMALIZED_SUM"},
    {"UMAX", "UnboundedSum", "SUM"},
}};

constexpr std::array<Names, 5> kHedgeNames = {{
    {"not", "Not", "NOT"},
    {"very", "Very", "VERY"},
    {"somewhat", "Somewhat", "SOMEWHAT"},
    {"extremely", "Extremely", "EXTREMELY"},
    {"seldom", "Seldom", "SELDOM"},
}};

constexpr std::array<Names, kDefuzzifierCount> kDefuzzifierNames = {{
    {"COG", "Centroid", "CENTROID"},
    {"COA", "Bisector", "BISECTOR"},
    {"MM", "MeanOfMaximum", "MOM"},
    {"LM", "SmallestOfMaximum", "SOM"},
    {"RM", "LargestOfMaximum", "LOM"},
    {"COGS", "WeightedAverage", "WEIGHTED_AVERAGE"},
    {"COGSS", "WeightedSum", "WEIGHTED_SUM"},
}};

template <typename Enum, std::size_t N>
std::optional<Enum> parse(const std::array<Names, N>& names, std::string_view name) {
  for (std::size_t i = 0; i < N; ++i) {
    if (iequals(name, names[i].fcl) || iequals(name, names[i].fuzzylite) ||
        iequals(name, names[i].other))
      return static_cast<Enum>(i);
  }
  return std::nullopt;
}

}  // namespace

std::string_view fcl_name(TNorm norm) { return kTNormNames[static_cast<std::size_t>(norm)].fcl; }
std::string_view fcl_name(SNorm norm) { return kSNormNames[static_cast<std::size_t>(norm)].fcl; }
std::string_view fcl_name(Hedge hedge) { return kHedgeNames[static_cast<std::size_t>(hedge)].fcl; }
std::string_view fcl_name(Defuzzifier method) {
  return kDefuzzifierNames[static_cast<std::size_t>(method)].fcl;
}

std::string_view fuzzylite_name(TNorm norm) { return kTNormNames[static_cast<std::size_t>(norm)].fuzzylite; }
std::string_view fuzzylite_name(SNorm norm) { return kSNormNames[static_cast<std::size_t>(norm)].fuzzylite; }
std::string_view fuzzylite_name(Defuzzifier method) {
  return kDefuzzifierNames[static_cast<std::size_t>(method)].fuzzylite;
}

std::optional<TNorm> parse_tnorm(std::string_view name) { return parse<TNorm>(kTNormNames, name); }
std::optional<SNorm> parse_snorm(std::string_view name) {
  if (iequals(name, "BOUNDED_SUM") || iequals(name, "BSUM")) return SNorm::kBoundedSum;
  return parse<SNorm>(kSNormNames, name);
}
std::optional<Hedge> parse_hedge(std::string_view name) { return parse<Hedge>(kHedgeNames, name); }
std::optional<Defuzzifier> parse_defuzzifier(std::string_view name) {
  return parse<Defuzzifier>(kDefuzzifierNames, name);
}

double apply_hedge(Hedge hedge, double x) {
  switch (hedge) {
    case Hedge::kNot: return 1.0 - x;
    case Hedge::kVery: return x * x;
    case Hedge::kSomewhat: return std::sqrt(x);
    case Hedge::kExtremely: return x <= 0.5 ? 2.0 * x * x : 1.0 - 2.0 * (1.0 - x) * (1.0 - x);
    case Hedge::kSeldom: return x <= 0.5 ? std::sqrt(0.5 * x) : 1.0 - std::sqrt(0.5 * (1.0 - x));
  }
  return x;
}

}  // namespace frameplan::fuzzy
