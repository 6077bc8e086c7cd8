// The FCL parser's rule blocks: RULEBLOCK (its AND, OR, ACT and ACCU operators and the
// activation directive inside it), each RULE (conclusions, weight) and its condition as a
// tree of OR, AND, NOT, parentheses and "variable IS [hedges] term".
#include <cmath>
#include <set>
#include <string>
#include <utility>

#include "fcl_parser.h"

namespace frameplan::fuzzy::internal::fcl {
namespace {


bool is_keyword(const std::string& upper_text) {
  static const std::set<std::string> kKeywords = {
      "IF", "THEN", "AND", "OR", "NOT", "IS", "WITH", "RULE", "END_RULEBLOCK", "END_FUZZIFY",
      "END_DEFUZZIFY", "END_VAR", "END_FUNCTION_BLOCK", "TERM", "RANGE", "METHOD", "ACCU",
      "DEFAULT", "LOCK", "ACT"};
  return kKeywords.count(upper_text) != 0;
}

}  // namespace


void Parser::parse_ruleblock() {
  const Token& kw = next();
  RuleBlock block;
  block.location = kw.at;
  if (peek().kind == Kind::kIdent && !peek_word("AND") && !peek_word("OR") && !peek_word("ACT") &&
      !peek_word("ACCU") && !peek_word("RULE") && !peek_word("END_RULEBLOCK"))
    block.name = next().text;
  while (!peek_word("END_RULEBLOCK")) {
    if (peek().kind == Kind::kEnd) fail(peek(), "expected END_RULEBLOCK before the end of the file");
    if (peek_word("AND")) {
      next();
      expect_symbol(":");
      block.conjunction = parse_tnorm_value("a t-norm");
      expect_symbol(";");
    } else if (peek_word("OR")) {
      next();
      expect_symbol(":");
      block.disjunction = parse_snorm_value("an s-norm");
      expect_symbol(";");
    } else if (peek_word("ACT")) {
      next();
      expect_symbol(":");
      block.implication = parse_tnorm_value("an implication t-norm");
      expect_symbol(";");
    } else if (peek_word("ACCU")) {
      next();
      expect_symbol(":");
      block.accumulation = parse_snorm_value("an accumulation s-norm");
      expect_symbol(";");
    } else if (peek_word("RULE")) {
      block.rules.push_back(parse_rule(block));
    } else {
      fail(peek(), "expected AND, OR, ACT, ACCU, RULE or END_RULEBLOCK, found " + describe(peek()));
    }
  }
  const Token& end = next();
  // The activation directive between RULEBLOCK and END_RULEBLOCK, if any.
  const auto before = [](SourceLocation a, SourceLocation b) {
    return a.line < b.line || (a.line == b.line && a.column < b.column);
  };
  for (auto& [at, activation] : activations_) {
    if (before(kw.at, at) && before(at, end.at)) {
      if (claimed_.count(at.line) != 0) continue;
      if (block_has_activation_) fail(at, "a second activation directive in rule block " + block.name);
      block.activation = activation;
      block_has_activation_ = true;
      claimed_.insert(at.line);
    }
  }
  block_has_activation_ = false;
  kb_.rule_blocks.push_back(std::move(block));
}

Rule Parser::parse_rule(const RuleBlock& block) {
  const Token& kw = next();
  Rule rule;
  rule.location = kw.at;
  const Token& number = peek();
  if (number.kind != Kind::kNumber || number.number != std::floor(number.number) || number.number < 1 ||
      number.number > 1e9)
    fail(number, "expected a rule number (a whole number from 1), found " + describe(number));
  rule.number = static_cast<int>(next().number);
  for (const Rule& other : block.rules) {
    if (other.number == rule.number) fail(number, "duplicate rule number " + std::to_string(rule.number));
  }
  expect_symbol(":");
  expect_word("IF");
  rule_ = &rule;
  rule.root = parse_or();
  if (peek_symbol(")")) fail(peek(), "unbalanced parentheses: ')' without a matching '('");
  if (!peek_word("THEN")) fail(peek(), "expected THEN (or AND, OR), found " + describe(peek()));
  next();
  for (;;) {
    Conclusion c;
    const Token& var = expect_ident("an output variable name");
    c.variable = var.text;
    c.location = var.at;
    expect_word("IS");
    if (parse_hedge(peek().text) && peek(1).kind == Kind::kIdent && !is_keyword(upper(peek(1).text)))
      fail(peek(), "hedges are not supported in conclusions");
    c.term = expect_ident("a term name").text;
    rule.conclusions.push_back(c);
    if (peek_symbol(",") || peek_word("AND")) {
      next();
      continue;
    }
    break;
  }
  if (peek_word("WITH")) {
    next();
    const Token& w = peek();
    rule.weight = expect_number("a rule weight");
    if (!(rule.weight >= 0.0 && rule.weight <= 1.0)) fail(w, "rule weight must lie in [0, 1], found " + w.text);
  }
  if (peek_symbol(";")) next();
  else if (!peek_word("RULE") && !peek_word("END_RULEBLOCK"))
    fail(peek(), "expected ';', WITH, RULE or END_RULEBLOCK after the rule, found " + describe(peek()));
  rule_ = nullptr;
  return rule;
}

int Parser::add(Condition c) {
  rule_->conditions.push_back(std::move(c));
  return static_cast<int>(rule_->conditions.size()) - 1;
}

int Parser::parse_or() {
  int left = parse_and();
  while (peek_word("OR")) {
    const Token& op = next();
    const int right = parse_and();
    Condition c;
    c.kind = Condition::Kind::kOr;
    c.left = left;
    c.right = right;
    c.location = op.at;
    left = add(std::move(c));
  }
  return left;
}

int Parser::parse_and() {
  int left = parse_unary();
  while (peek_word("AND")) {
    const Token& op = next();
    const int right = parse_unary();
    Condition c;
    c.kind = Condition::Kind::kAnd;
    c.left = left;
    c.right = right;
    c.location = op.at;
    left = add(std::move(c));
  }
  return left;
}

int Parser::parse_unary() {
  if (++depth_ > 200) fail(peek(), "condition nested too deeply (more than 200 levels)");
  int result;
  if (peek_word("NOT")) {
    const Token& op = next();
    const int operand = parse_unary();
    Condition& inner = rule_->conditions[operand];
    if (inner.kind == Condition::Kind::kIs) {
      inner.hedges.insert(inner.hedges.begin(), Hedge::kNot);  // NOT x IS a == x IS NOT a
      result = operand;
    } else {
      Condition c;
      c.kind = Condition::Kind::kNot;
      c.left = operand;
      c.location = op.at;
      result = add(std::move(c));
    }
  } else if (peek_symbol("(")) {
    const Token& open = next();
    result = parse_or();
    if (!peek_symbol(")"))
      fail(peek(), "unbalanced parentheses: expected ')' to close the '(' at line " + std::to_string(open.at.line) +
                       ", column " + std::to_string(open.at.column) + ", found " + describe(peek()));
    next();
  } else {
    result = parse_atom();
  }
  --depth_;
  return result;
}

int Parser::parse_atom() {
  const Token& var = peek();
  if (var.kind != Kind::kIdent || is_keyword(upper(var.text)))
    fail(var, "expected a variable name, NOT or '(', found " + describe(var));
  next();
  Condition c;
  c.kind = Condition::Kind::kIs;
  c.variable = var.text;
  c.location = var.at;
  expect_word("IS");
  while (peek().kind == Kind::kIdent && parse_hedge(peek().text) && peek(1).kind == Kind::kIdent &&
         !is_keyword(upper(peek(1).text))) {
    c.hedges.push_back(*parse_hedge(next().text));
  }
  if (peek_word("NOT") && peek(1).kind == Kind::kIdent) {
    next();
    c.hedges.push_back(Hedge::kNot);
    while (peek().kind == Kind::kIdent && parse_hedge(peek().text) && peek(1).kind == Kind::kIdent &&
           !is_keyword(upper(peek(1).text))) {
      c.hedges.push_back(*parse_hedge(next().text));
    }
  }
  const Token& term = peek();
  if (term.kind != Kind::kIdent || is_keyword(upper(term.text)))
    fail(term, "expected a term name after IS, found " + describe(term));
  c.term = next().text;
  return add(std::move(c));
}

}  // namespace frameplan::fuzzy::internal::fcl
