#include <charconv>
#include <cmath>
#include <set>
#include <sstream>

#include "frameplan/fuzzy/fcl.h"

namespace frameplan::fuzzy {
namespace {

void write_condition(const Rule& rule, int node, std::ostringstream& out, bool parenthesize) {
  const Condition& c = rule.conditions[node];
  switch (c.kind) {
    case Condition::Kind::kIs:
      out << c.variable << " is ";
      for (Hedge h : c.hedges) out << fcl_name(h) << ' ';
      out << c.term;
      return;
    case Condition::Kind::kNot:
      out << "not (";
      write_condition(rule, c.left, out, false);
      out << ')';
      return;
    case Condition::Kind::kAnd:
    case Condition::Kind::kOr: {
      if (parenthesize) out << '(';
      const Condition& left = rule.conditions[c.left];
      const Condition& right = rule.conditions[c.right];
      // Left-associative: a left operand of the same operator needs no parentheses.
      const bool left_binary = left.kind == Condition::Kind::kAnd || left.kind == Condition::Kind::kOr;
      const bool right_binary = right.kind == Condition::Kind::kAnd || right.kind == Condition::Kind::kOr;
      write_condition(rule, c.left, out, left_binary && left.kind != c.kind);
      out << (c.kind == Condition::Kind::kAnd ? " and " : " or ");
      write_condition(rule, c.right, out, right_binary);
      if (parenthesize) out << ')';
      return;
    }
  }
}

void write_term(const Term& t, std::ostringstream& out) {
  out << "  TERM " << t.name << " := ";
  if (t.shape == TermShape::kSingleton) {
    out << format_number(t.parameters[0]);
  } else if (t.shape == TermShape::kDiscrete) {
    for (std::size_t i = 0; i < t.parameters.size(); i += 2) {
      if (i > 0) out << ' ';
      out << '(' << format_number(t.parameters[i]) << ", "
          << format_number(t.height * t.parameters[i + 1]) << ')';
    }
  } else {
    out << shape_name(t.shape);
    for (double p : t.parameters) out << ' ' << format_number(p);
    if (t.height != 1.0) out << ' ' << format_number(t.height);
  }
  out << ";\n";
}

// fuzzylite 6 writes and reads the unbounded sum as "UnboundedSum" (it does not know
// UMAX); we read both and write its spelling so that it reads our files.
std::string_view snorm_text(SNorm s) { return s == SNorm::kUnboundedSum ? "UnboundedSum" : fcl_name(s); }

void write_range(double lo, double hi, std::ostringstream& out) {
  out << "  RANGE := (" << format_number(lo) << " .. " << format_number(hi) << ");\n";
}

}  // namespace

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string format_rule(const Rule& rule) {
  std::ostringstream out;
  out << "if ";
  if (rule.root >= 0) write_condition(rule, rule.root, out, false);
  out << " then ";
  for (std::size_t i = 0; i < rule.conclusions.size(); ++i) {
    if (i > 0) out << " and ";
    out << rule.conclusions[i].variable << " is " << rule.conclusions[i].term;
  }
  if (rule.weight != 1.0) out << " with " << format_number(rule.weight);
  return out.str();
}

std::string write_fcl(const KnowledgeBase& kb) {
  std::ostringstream out;
  out << "FUNCTION_BLOCK " << (kb.name.empty() ? "frameplan" : kb.name) << "\n\n";
  // frameplan's extension (a comment to other tools): chained rules read crisp values.
  if (kb.chaining == Chaining::kCrisp) out << "// frameplan: chaining crisp\n\n";
  out << "VAR_INPUT\n";
  for (const auto& v : kb.inputs) out << "  " << v.name << ": REAL;\n";
  out << "END_VAR\n\nVAR_OUTPUT\n";
  for (const auto& v : kb.outputs) out << "  " << v.name << ": REAL;\n";
  out << "END_VAR\n\n";
  for (const auto& v : kb.inputs) {
    out << "FUZZIFY " << v.name << "\n";
    write_range(v.minimum, v.maximum, out);
    for (const Term& t : v.terms) write_term(t, out);
    out << "END_FUZZIFY\n\n";
  }
  for (const auto& v : kb.outputs) {
    out << "DEFUZZIFY " << v.name << "\n";
    write_range(v.minimum, v.maximum, out);
    for (const Term& t : v.terms) write_term(t, out);
    out << "  METHOD : " << fcl_name(v.method) << ";\n";
    out << "  ACCU : " << snorm_text(kb.accumulation_of(v)) << ";\n";
    out << "  DEFAULT := " << format_number(v.default_value) << (v.lock_previous ? " | NC" : "") << ";\n";
    if (v.lock_range) out << "  LOCK : RANGE;\n";
    out << "END_DEFUZZIFY\n\n";
  }
  for (const RuleBlock& b : kb.rule_blocks) {
    out << "RULEBLOCK " << (b.name.empty() ? "rules" + std::to_string(&b - kb.rule_blocks.data() + 1) : b.name) << "\n";
    out << "  AND : " << fcl_name(b.conjunction) << ";\n";
    out << "  OR : " << snorm_text(b.disjunction) << ";\n";
    out << "  ACT : " << fcl_name(b.implication) << ";\n";
    // frameplan's extension (a comment to other tools): fuzzylite's activation method.
    if (b.activation.kind != Activation::Kind::kGeneral) {
      out << "  // frameplan: activation " << activation_text(b.activation) << "\n";
    }
    // The rules' own numbers when they are all positive and distinct, else 1, 2, ...
    std::set<int> numbers;
    for (const Rule& r : b.rules) {
      if (r.number > 0) numbers.insert(r.number);
    }
    const bool own_numbers = numbers.size() == b.rules.size();
    for (std::size_t i = 0; i < b.rules.size(); ++i) {
      const Rule& r = b.rules[i];
      out << "  RULE " << (own_numbers ? r.number : static_cast<int>(i) + 1) << " : " << format_rule(r) << ";\n";
    }
    out << "END_RULEBLOCK\n\n";
  }
  out << "END_FUNCTION_BLOCK\n";
  return out.str();
}

}  // namespace frameplan::fuzzy
