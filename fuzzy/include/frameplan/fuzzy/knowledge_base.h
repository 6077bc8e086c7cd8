// A knowledge base: linguistic variables, their terms, and rule blocks, as read from an
// FCL file or built in code. This is the editable, cold description; Engine::compile turns
// it into flat arrays for evaluation.
//
// Rules may use an output variable in their antecedent (forward chaining, thesis F2): a
// derived concept such as "overly complex" is concluded from "a lot of lights" and "high
// geometric complexity" and then used by further rules. How such an antecedent reads the
// output is the knowledge base's Chaining (below): by default as fuzzylite 6 reads it.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "frameplan/fuzzy/errors.h"
#include "frameplan/fuzzy/operators.h"
#include "frameplan/fuzzy/terms.h"

namespace frameplan::fuzzy {

struct InputVariable {
  std::string name;
  double minimum = 0.0;
  double maximum = 1.0;
  std::vector<Term> terms;
  SourceLocation location;
};

struct OutputVariable {
  std::string name;
  double minimum = 0.0;
  double maximum = 1.0;
  std::vector<Term> terms;
  Defuzzifier method = Defuzzifier::kCentroid;
  // ACCU; when unset, the ACCU of the rule blocks concluding on it, else MAX.
  std::optional<SNorm> accumulation;
  // DEFAULT: the value when no rule fired (nan: none).
  double default_value = std::nan("");
  // DEFAULT := ... | NC (or DEFAULT := NC): when no rule fired, keep the previous value.
  bool lock_previous = false;
  // LOCK : RANGE: clamp the crisp value to the range.
  bool lock_range = false;
  SourceLocation location;
};

// An antecedent as a small tree stored in a vector; children are indices into it.
struct Condition {
  enum class Kind { kIs, kAnd, kOr, kNot };
  Kind kind = Kind::kIs;
  // kIs: "variable IS hedges... term". Hedges apply right to left, as in English:
  // "very not a" is very(not(a)).
  std::string variable;
  std::string term;
  std::vector<Hedge> hedges;
  int left = -1;   // kAnd, kOr, kNot (the operand)
  int right = -1;  // kAnd, kOr
  SourceLocation location;
};

struct Conclusion {
  std::string variable;
  std::string term;
  SourceLocation location;
};

struct Rule {
  int number = 0;  // RULE n
  std::vector<Condition> conditions;
  int root = -1;  // index of the antecedent's root in conditions
  std::vector<Conclusion> conclusions;
  double weight = 1.0;  // WITH w, in [0, 1]
  SourceLocation location;
};

// How a rule block fires its rules: fuzzylite 6's activation methods (RuleBlock
// activation), General being the IEC 61131-7 behaviour. In FCL, frameplan's extension is
// a line comment in the RULEBLOCK, which other tools skip:
//   // frameplan: activation highest 2
// (general, first N [T], last N [T], highest N, lowest N, proportional, threshold OP T,
// OP one of < <= == != >= >). As fuzzylite compares degrees, a rule fires only with a
// degree above 1e-6 and the comparisons allow 1e-6.
struct Activation {
  enum class Kind : std::uint8_t { kGeneral, kFirst, kLast, kHighest, kLowest, kProportional, kThreshold };
  enum class Comparison : std::uint8_t { kLess, kLessOrEqual, kEqual, kNotEqual, kGreaterOrEqual, kGreater };
  Kind kind = Kind::kGeneral;
  // General: every rule in order, each firing as it is evaluated.
  // First / Last: the first (last) `count` rules in order (in reverse) whose degree is at
  //   least `threshold`, each firing as it is evaluated.
  // Highest / Lowest: every rule evaluated, then the `count` with the highest (lowest)
  //   degrees fire, in that order.
  // Proportional: every rule evaluated, then each fires with its degree over their sum.
  // Threshold: every rule whose degree compares with `threshold` by `comparison` fires,
  //   each as it is evaluated.
  int count = 1;
  double threshold = 0.0;
  Comparison comparison = Comparison::kGreaterOrEqual;
  bool operator==(const Activation&) const = default;
};
// "highest 2", "threshold >= 0.25", "general", ... (fuzzylite's FLL capitalises the
// method: "Highest 2").
std::string activation_text(const Activation& a);
// The inverse, the method's name in any case; nullopt when it is none of them or its
// numbers are out of range (a count from 1, a threshold in [0, 1]).
std::optional<Activation> parse_activation(std::string_view text);

struct RuleBlock {
  std::string name;
  TNorm conjunction = TNorm::kMinimum;  // AND
  SNorm disjunction = SNorm::kMaximum;  // OR
  TNorm implication = TNorm::kMinimum;  // ACT
  std::optional<SNorm> accumulation;    // ACCU (standard place; fuzzylite puts it in DEFUZZIFY)
  Activation activation;
  std::vector<Rule> rules;
  SourceLocation location;
};

// What "output IS term" in an antecedent reads.
enum class Chaining : std::uint8_t {
  // fuzzylite 6's reading: the term's activation degree in the output's aggregated fuzzy
  // set so far (the output's ACCU over the degrees of the rules concluding "output IS
  // term" that fired before this one), rules taken in order, block by block. A rule
  // before the ones concluding on the output reads 0; cycles are allowed.
  kActivation,
  // The term's membership at the output's crisp (defuzzified) value: outputs are computed
  // in dependency order, every rule concluding on an output before any rule reading it,
  // and a cycle between outputs is an error. In FCL the line comment
  // `// frameplan: chaining crisp` (other tools ignore it) asks for it.
  kCrisp,
};
std::string_view chaining_name(Chaining c);  // "activation", "crisp"

struct KnowledgeBase {
  std::string name;         // FUNCTION_BLOCK name
  std::string source_file;  // for error messages; may be empty
  std::vector<InputVariable> inputs;
  std::vector<OutputVariable> outputs;
  std::vector<RuleBlock> rule_blocks;
  Chaining chaining = Chaining::kActivation;

  // Throws InputError naming the place and what is wrong: duplicate names, empty or
  // inverted ranges, bad term parameters, undefined variables or terms in rules, weights
  // outside [0, 1], defuzzifiers that do not fit the output's terms, chaining cycles
  // (with Chaining::kCrisp).
  void validate() const;

  // The s-norm output `output` aggregates with: its ACCU, else the ACCU of the first rule
  // block with one that concludes on it, else MAX.
  SNorm accumulation_of(const OutputVariable& output) const;

  const InputVariable* find_input(std::string_view name) const;
  const OutputVariable* find_output(std::string_view name) const;
};

}  // namespace frameplan::fuzzy
