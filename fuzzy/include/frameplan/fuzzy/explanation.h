// Why the engine decided what it did, for one evaluation: each input's membership in each
// of its terms, each rule's firing strength and weight, each output's aggregated shape,
// crisp value, chosen term and runner-up with the margin between them. As text for people
// and as JSON for tools.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace frameplan::fuzzy {

struct TermDegree {
  std::string term;
  double degree = 0.0;
};

struct InputExplanation {
  std::string variable;
  double value = 0.0;       // as given
  double used_value = 0.0;  // clamped to the range
  bool clamped = false;     // the given value was outside the range (or infinite)
  std::vector<TermDegree> memberships;
};

struct RuleExplanation {
  std::string block;
  int number = 0;
  std::string text;        // the rule as FCL
  double antecedent = 0.0;  // degree of the antecedent
  double weight = 1.0;
  double strength = 0.0;    // antecedent * weight: the firing strength
};

struct OutputExplanation {
  std::string variable;
  double value = 0.0;  // crisp; nan when no rule fired and there is no default
  bool no_rule_fired = false;
  bool used_default = false;
  bool used_previous = false;  // DEFAULT ... | NC
  std::string method;          // COG, COA, ...
  bool exact = false;          // integrated over breakpoints (else adaptive or sampled)
  std::vector<TermDegree> activations;              // aggregated degree per output term
  std::vector<std::pair<double, double>> shape;     // (x, membership) of the aggregated shape
  std::string chosen;      // empty when value is nan
  std::string runner_up;   // empty with one term
  double chosen_membership = 0.0;
  double runner_up_membership = 0.0;
  double margin = 0.0;
};

struct Explanation {
  std::vector<InputExplanation> inputs;
  std::vector<RuleExplanation> rules;
  std::vector<OutputExplanation> outputs;

  std::string to_text() const;
  std::string to_json() const;  // one JSON object
};

}  // namespace frameplan::fuzzy
