#include "frameplan/fuzzy/knowledge_base.h"

#include <algorithm>
#include <charconv>
#include <iterator>
#include <sstream>

#include <cmath>
#include <functional>
#include <set>

#include "dependency_order.h"
#include "frameplan/fuzzy/fcl.h"
#include "text_util.h"

namespace frameplan::fuzzy {
namespace {

[[noreturn]] void fail(const KnowledgeBase& kb, SourceLocation location,
                       const std::string& message) {
  throw InputError(kb.source_file, location, message);
}

void check_range(const KnowledgeBase& kb, const std::string& name, double minimum,
                 double maximum, SourceLocation location) {
  if (!std::isfinite(minimum) || !std::isfinite(maximum))
    fail(kb, location, "variable '" + name + "': RANGE must be finite");
  if (minimum == maximum)
    fail(kb, location, "variable '" + name + "': RANGE is empty (minimum == maximum)");
  if (minimum > maximum)
    fail(kb, location, "variable '" + name + "': RANGE is inverted (minimum > maximum)");
}

void check_terms(const KnowledgeBase& kb, const std::string& variable,
                 const std::vector<Term>& terms, SourceLocation location) {
  if (terms.empty()) fail(kb, location, "variable '" + variable + "' has no terms");
  std::set<std::string> names;
  for (const Term& term : terms) {
    if (!names.insert(term.name).second)
      fail(kb, term.location, "duplicate term '" + term.name + "' in variable '" + variable + "'");
    const std::string problem = check_term(term);
    if (!problem.empty())
      fail(kb, term.location, "term '" + variable + "." + term.name + "': " + problem);
  }
}

const Term* find_term(const std::vector<Term>& terms, const std::string& name) {
  for (const Term& term : terms) {
    if (term.name == name) return &term;
  }
  return nullptr;
}

}  // namespace

const InputVariable* KnowledgeBase::find_input(std::string_view name) const {
  for (const auto& v : inputs) {
    if (v.name == name) return &v;
  }
  return nullptr;
}

const OutputVariable* KnowledgeBase::find_output(std::string_view name) const {
  for (const auto& v : outputs) {
    if (v.name == name) return &v;
  }
  return nullptr;
}

void KnowledgeBase::validate() const {
  std::set<std::string> names;
  for (const auto& v : inputs) {
    if (!names.insert(v.name).second) fail(*this, v.location, "duplicate variable '" + v.name + "'");
    check_range(*this, v.name, v.minimum, v.maximum, v.location);
    check_terms(*this, v.name, v.terms, v.location);
  }
  for (const auto& v : outputs) {
    if (!names.insert(v.name).second) fail(*this, v.location, "duplicate variable '" + v.name + "'");
    check_range(*this, v.name, v.minimum, v.maximum, v.location);
    check_terms(*this, v.name, v.terms, v.location);
    std::size_t singletons = 0;
    for (const Term& t : v.terms) singletons += t.shape == TermShape::kSingleton ? 1 : 0;
    if (singletons != 0 && singletons != v.terms.size())
      fail(*this, v.location,
           "output '" + v.name + "' mixes singleton and shaped terms; use one kind");
    const bool singleton_method =
        v.method == Defuzzifier::kWeightedAverage || v.method == Defuzzifier::kWeightedSum;
    if (singleton_method && singletons == 0)
      fail(*this, v.location,
           "output '" + v.name + "': METHOD " + std::string(fcl_name(v.method)) +
               " needs singleton terms");
    if (v.method == Defuzzifier::kBisector && singletons != 0)
      fail(*this, v.location, "output '" + v.name + "': METHOD COA needs shaped terms, not singletons");
    if (std::isinf(v.default_value))
      fail(*this, v.location, "output '" + v.name + "': DEFAULT must be a number or nan");
  }
  // Rule block names are labels only; fuzzylite allows repeats, and so do we.
  for (const RuleBlock& block : rule_blocks) {
    std::set<int> numbers;
    for (const Rule& rule : block.rules) {
      if (rule.number > 0 && !numbers.insert(rule.number).second)
        fail(*this, rule.location, "duplicate rule number " + std::to_string(rule.number));
      if (!(rule.weight >= 0.0 && rule.weight <= 1.0))
        fail(*this, rule.location, "rule weight must lie in [0, 1]");
      if (rule.root < 0 || rule.root >= static_cast<int>(rule.conditions.size()))
        fail(*this, rule.location, "rule has no antecedent");
      if (rule.conclusions.empty()) fail(*this, rule.location, "rule has no conclusion");
      for (const Condition& c : rule.conditions) {
        const int n = static_cast<int>(rule.conditions.size());
        const auto bad_child = [n](int i) { return i < 0 || i >= n; };
        if (c.kind == Condition::Kind::kIs) {
          const std::vector<Term>* terms = nullptr;
          if (const auto* in = find_input(c.variable)) terms = &in->terms;
          if (const auto* out = find_output(c.variable)) terms = &out->terms;
          if (terms == nullptr) fail(*this, c.location, "undefined variable '" + c.variable + "'");
          if (find_term(*terms, c.term) == nullptr)
            fail(*this, c.location, "unknown term '" + c.term + "' of variable '" + c.variable + "'");
        } else if (bad_child(c.left) ||
                   (c.kind != Condition::Kind::kNot && bad_child(c.right))) {
          fail(*this, c.location, "malformed condition tree");
        }
      }
      for (const Conclusion& c : rule.conclusions) {
        const auto* out = find_output(c.variable);
        if (out == nullptr) {
          if (find_input(c.variable) != nullptr)
            fail(*this, c.location, "'" + c.variable + "' is an input; a rule can only conclude on an output");
          fail(*this, c.location, "undefined variable '" + c.variable + "'");
        }
        if (find_term(out->terms, c.term) == nullptr)
          fail(*this, c.location, "unknown term '" + c.term + "' of variable '" + c.variable + "'");
      }
    }
  }
  if (chaining == Chaining::kCrisp) (void)internal::output_order(*this);  // cycles
}

namespace {
constexpr const char* kComparisons[] = {"<", "<=", "==", "!=", ">=", ">"};
}

std::string activation_text(const Activation& a) {
  switch (a.kind) {
    case Activation::Kind::kGeneral: return "general";
    case Activation::Kind::kFirst: return "first " + std::to_string(a.count) + ' ' + format_number(a.threshold);
    case Activation::Kind::kLast: return "last " + std::to_string(a.count) + ' ' + format_number(a.threshold);
    case Activation::Kind::kHighest: return "highest " + std::to_string(a.count);
    case Activation::Kind::kLowest: return "lowest " + std::to_string(a.count);
    case Activation::Kind::kProportional: return "proportional";
    case Activation::Kind::kThreshold:
      return std::string("threshold ") + kComparisons[static_cast<int>(a.comparison)] + ' ' + format_number(a.threshold);
  }
  return "general";
}

std::optional<Activation> parse_activation(std::string_view text) {
  const std::vector<std::string> w = internal::words_of(text);
  if (w.empty()) return std::nullopt;
  std::string method = w[0];
  for (char& c : method) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const auto number = [&](std::size_t i, double lo, double hi, bool whole) -> std::optional<double> {
    if (i >= w.size()) return std::nullopt;
    double v = 0;
    const char* b = w[i].data();
    const auto [end, ec] = std::from_chars(b, b + w[i].size(), v);
    if (ec != std::errc() || end != b + w[i].size() || !(v >= lo && v <= hi) || (whole && v != std::floor(v))) {
      return std::nullopt;
    }
    return v;
  };
  Activation a;
  std::size_t used = 1;
  if (method == "general") {
    a.kind = Activation::Kind::kGeneral;
  } else if (method == "first" || method == "last" || method == "highest" || method == "lowest") {
    a.kind = method == "first"  ? Activation::Kind::kFirst
             : method == "last" ? Activation::Kind::kLast
             : method == "highest" ? Activation::Kind::kHighest
                                   : Activation::Kind::kLowest;
    const auto count = number(1, 1, 1e9, true);
    if (!count) return std::nullopt;
    a.count = static_cast<int>(*count);
    used = 2;
    if ((method == "first" || method == "last") && w.size() > 2) {
      const auto t = number(2, 0, 1, false);
      if (!t) return std::nullopt;
      a.threshold = *t;
      used = 3;
    }
  } else if (method == "proportional") {
    a.kind = Activation::Kind::kProportional;
  } else if (method == "threshold") {
    if (w.size() < 3) return std::nullopt;
    const auto op = std::find(std::begin(kComparisons), std::end(kComparisons), w[1]);
    const auto t = number(2, 0, 1, false);
    if (op == std::end(kComparisons) || !t) return std::nullopt;
    a.kind = Activation::Kind::kThreshold;
    a.comparison = static_cast<Activation::Comparison>(op - std::begin(kComparisons));
    a.threshold = *t;
    used = 3;
  } else {
    return std::nullopt;
  }
  if (used != w.size()) return std::nullopt;
  return a;
}

SNorm KnowledgeBase::accumulation_of(const OutputVariable& output) const {
  if (output.accumulation) return *output.accumulation;
  for (const RuleBlock& b : rule_blocks) {
    if (!b.accumulation) continue;
    for (const Rule& r : b.rules) {
      for (const Conclusion& c : r.conclusions) {
        if (c.variable == output.name) return *b.accumulation;
      }
    }
  }
  return SNorm::kMaximum;
}

std::string_view chaining_name(Chaining c) {
  return c == Chaining::kCrisp ? "crisp" : "activation";
}

namespace internal {

std::vector<int> output_order(const KnowledgeBase& kb) {
  const int n = static_cast<int>(kb.outputs.size());
  const auto output_index = [&](const std::string& name) {
    for (int i = 0; i < n; ++i) {
      if (kb.outputs[i].name == name) return i;
    }
    return -1;
  };
  // uses[o]: outputs used by rules concluding on o, with the rule that uses it.
  std::vector<std::vector<std::pair<int, SourceLocation>>> uses(n);
  for (const RuleBlock& block : kb.rule_blocks) {
    for (const Rule& rule : block.rules) {
      for (const Conclusion& c : rule.conclusions) {
        const int o = output_index(c.variable);
        if (o < 0) continue;
        for (const Condition& cond : rule.conditions) {
          if (cond.kind != Condition::Kind::kIs) continue;
          const int p = output_index(cond.variable);
          if (p >= 0) uses[o].push_back({p, rule.location});
        }
      }
    }
  }
  std::vector<int> state(n, 0);  // 0 new, 1 on the stack, 2 done
  std::vector<int> order;
  std::vector<int> stack;
  std::function<void(int)> visit = [&](int o) {
    state[o] = 1;
    stack.push_back(o);
    for (const auto& [p, location] : uses[o]) {
      if (state[p] == 1) {
        std::string cycle;
        auto it = std::find(stack.begin(), stack.end(), p);
        for (; it != stack.end(); ++it) cycle += kb.outputs[*it].name + " -> ";
        cycle += kb.outputs[p].name;
        throw InputError(kb.source_file, location,
                         "rule chaining cycle between output variables: " + cycle);
      }
      if (state[p] == 0) visit(p);
    }
    stack.pop_back();
    state[o] = 2;
    order.push_back(o);
  };
  for (int o = 0; o < n; ++o) {
    if (state[o] == 0) visit(o);
  }
  return order;
}

}  // namespace internal
}  // namespace frameplan::fuzzy
