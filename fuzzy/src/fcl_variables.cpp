// The FCL parser's variable blocks: VAR_INPUT / VAR_OUTPUT declarations, FUZZIFY (an
// input's RANGE and TERMs) and DEFUZZIFY (an output's RANGE, TERMs, METHOD, ACCU, DEFAULT
// and LOCK), each term's shape and parameters, and the range inferred when none is given.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "fcl_parser.h"

namespace frameplan::fuzzy::internal::fcl {
namespace {


template <typename V>
void sort_like_declaration(std::vector<V>& vars, const std::vector<std::string>& order) {
  std::stable_sort(vars.begin(), vars.end(), [&](const V& a, const V& b) {
    return std::find(order.begin(), order.end(), a.name) < std::find(order.begin(), order.end(), b.name);
  });
}

}  // namespace


void Parser::parse_var(bool input) {
  const std::string end = "END_VAR";
  next();
  while (!peek_word(end)) {
    const Token& name = expect_ident("a variable name or END_VAR");
    if (declared_inputs_.count(name.text) || declared_outputs_.count(name.text))
      fail(name, "duplicate variable '" + name.text + "'");
    expect_symbol(":");
    expect_ident("a type (REAL)");
    if (peek_symbol(":=")) {  // an initial value: read and ignored
      next();
      expect_number("an initial value");
    }
    expect_symbol(";");
    (input ? declared_inputs_ : declared_outputs_)[name.text] = name.at;
    (input ? input_order_ : output_order_).push_back(name.text);
  }
  next();
}

void Parser::parse_range(double& lo, double& hi) {
  next();
  expect_symbol(":=");
  expect_symbol("(");
  lo = expect_number("the range minimum");
  expect_symbol("..");
  hi = expect_number("the range maximum");
  expect_symbol(")");
  expect_symbol(";");
}

Term Parser::parse_term() {
  const Token& kw = next();
  Term term;
  term.location = kw.at;
  term.name = expect_ident("a term name").text;
  expect_symbol(":=");
  const Token& first = peek();
  if (peek_symbol("(")) {
    term.shape = TermShape::kDiscrete;
    while (peek_symbol("(")) {
      next();
      term.parameters.push_back(expect_number("a point's x"));
      expect_symbol(",");
      term.parameters.push_back(expect_number("a point's membership"));
      expect_symbol(")");
    }
  } else if (first.kind == Kind::kNumber || (first.kind == Kind::kIdent && upper(first.text) == "NAN")) {
    term.shape = TermShape::kSingleton;
    term.parameters.push_back(expect_number("a singleton"));
  } else if (first.kind == Kind::kIdent) {
    std::vector<int> reorder;
    const auto shape = shape_from_name(first.text, &reorder);
    if (!shape) {
      fail(first, "unknown term shape '" + first.text +
                      "' (expected a point list, a singleton, or one of Triangle, Trapezoid, Rectangle, Ramp, "
                      "Gaussian, GaussianProduct, Bell, Sigmoid, SigmoidDifference, SigmoidProduct, SShape, "
                      "ZShape, PiShape, Cosine, Concave, Spike, Discrete)");
    }
    next();
    term.shape = *shape;
    std::vector<double> values;
    while (peek().kind == Kind::kNumber || peek_word("NAN") || peek_word("INF"))
      values.push_back(expect_number("a parameter"));
    if (term.shape == TermShape::kDiscrete) {
      term.parameters = values;
    } else {
      const auto expected = static_cast<std::size_t>(shape_parameter_count(term.shape));
      if (values.size() == expected + 1) {
        term.height = values.back();
        values.pop_back();
      }
      if (values.size() != expected) {
        fail(first, std::string(shape_name(term.shape)) + " takes " + std::to_string(expected) +
                        " parameters and an optional height, found " + std::to_string(values.size()));
      }
      if (!reorder.empty()) {
        std::vector<double> ordered(values.size());
        for (std::size_t i = 0; i < reorder.size(); ++i) ordered[i] = values[reorder[i]];
        values = ordered;
      }
      term.parameters = values;
    }
  } else {
    fail(first, "expected a term definition (point list, singleton or shape), found " + describe(first));
  }
  expect_symbol(";");
  return term;
}

void Parser::check_term_name(const std::vector<Term>& terms, const Term& term,
                             const std::string& variable) const {
  for (const Term& t : terms) {
    if (t.name == term.name)
      fail(term.location, "duplicate term '" + term.name + "' in variable '" + variable + "'");
  }
}

// The variable a FUZZIFY (input) or DEFUZZIFY (output) block names: declared on that
// side, and given one block only.
const Token& Parser::expect_block_variable(bool input) {
  const Token& name = expect_ident(input ? "an input variable name" : "an output variable name");
  const auto& mine = input ? declared_inputs_ : declared_outputs_;
  const auto& other = input ? declared_outputs_ : declared_inputs_;
  if (!mine.count(name.text)) {
    if (other.count(name.text)) {
      fail(name, "'" + name.text +
                     (input ? "' is an output (VAR_OUTPUT); FUZZIFY is for inputs"
                            : "' is an input (VAR_INPUT); DEFUZZIFY is for outputs"));
    }
    fail(name, "undefined variable '" + name.text +
                   (input ? "' (not declared in VAR_INPUT)" : "' (not declared in VAR_OUTPUT)"));
  }
  if (!defined_.insert(name.text).second) {
    fail(name, std::string("duplicate ") + (input ? "FUZZIFY" : "DEFUZZIFY") + " block for '" + name.text + "'");
  }
  return name;
}

// A RANGE or TERM line of a variable block; false (nothing read) for anything else.
template <typename Variable>
bool Parser::parse_range_or_term(Variable& v, bool& has_range) {
  if (peek_word("RANGE")) {
    v.location = peek().at;
    parse_range(v.minimum, v.maximum);
    has_range = true;
    return true;
  }
  if (peek_word("TERM")) {
    Term term = parse_term();
    check_term_name(v.terms, term, v.name);
    v.terms.push_back(std::move(term));
    return true;
  }
  return false;
}

void Parser::parse_fuzzify() {
  const Token& kw = next();
  InputVariable v;
  v.name = expect_block_variable(true).text;
  v.location = kw.at;
  bool has_range = false;
  while (!peek_word("END_FUZZIFY")) {
    if (!parse_range_or_term(v, has_range)) {
      fail(peek(), "expected RANGE, TERM or END_FUZZIFY, found " + describe(peek()));
    }
  }
  next();
  if (!has_range) infer_range(v.name, v.terms, kw.at, v.minimum, v.maximum);
  kb_.inputs.push_back(std::move(v));
  sort_like_declaration(kb_.inputs, input_order_);
}

// No RANGE (allowed by the standard): the span of the terms' points.
void Parser::infer_range(const std::string& name, const std::vector<Term>& terms, SourceLocation at, double& lo,
                         double& hi) const {
  lo = INFINITY;
  hi = -INFINITY;
  for (const Term& t : terms) {
    const bool pairs = t.shape == TermShape::kDiscrete;
    for (std::size_t i = 0; i < t.parameters.size(); i += pairs ? 2 : 1) {
      if (std::isfinite(t.parameters[i])) {
        lo = std::min(lo, t.parameters[i]);
        hi = std::max(hi, t.parameters[i]);
      }
      if (!pairs && t.shape != TermShape::kTriangle && t.shape != TermShape::kTrapezoid &&
          t.shape != TermShape::kRectangle && t.shape != TermShape::kDiscrete && t.shape != TermShape::kSingleton)
        fail(at, "variable '" + name + "' has no RANGE (needed for shape " + std::string(shape_name(t.shape)) + ")");
    }
  }
  if (!(lo < hi)) fail(at, "variable '" + name + "' has no RANGE and its terms do not span one");
}

SNorm Parser::parse_snorm_value(const std::string& what) {
  const Token& t = expect_ident(what);
  const auto s = parse_snorm(t.text);
  if (!s) fail(t, "unknown s-norm '" + t.text + "' (expected MAX, ASUM, BSUM, DSUM, ESUM, HSUM, NMAX, NSUM or UMAX)");
  return *s;
}
TNorm Parser::parse_tnorm_value(const std::string& what) {
  const Token& t = expect_ident(what);
  const auto s = parse_tnorm(t.text);
  if (!s) fail(t, "unknown t-norm '" + t.text + "' (expected MIN, PROD, BDIF, DPROD, EPROD, HPROD or NMIN)");
  return *s;
}

void Parser::parse_defuzzify() {
  const Token& kw = next();
  OutputVariable v;
  v.name = expect_block_variable(false).text;
  v.location = kw.at;
  bool has_range = false;
  while (!peek_word("END_DEFUZZIFY")) {
    if (parse_range_or_term(v, has_range)) {
      continue;
    } else if (peek_word("METHOD")) {
      next();
      expect_symbol(":");
      const Token& t = expect_ident("a defuzzification method");
      const auto m = parse_defuzzifier(t.text);
      if (!m) fail(t, "unknown METHOD '" + t.text + "' (expected COG, COA, MM, LM, RM, COGS or COGSS)");
      v.method = *m;
      expect_symbol(";");
    } else if (peek_word("ACCU")) {
      next();
      expect_symbol(":");
      v.accumulation = parse_snorm_value("an accumulation s-norm");
      expect_symbol(";");
    } else if (peek_word("DEFAULT")) {
      next();
      expect_symbol(":=");
      if (peek_word("NC")) {
        next();
        v.lock_previous = true;
      } else {
        v.default_value = expect_number("a default value, nan or NC");
      }
      if (peek_symbol("|")) {
        next();
        const Token& t = expect_ident("NC");
        if (upper(t.text) != "NC") fail(t, "expected NC after '|', found " + describe(t));
        v.lock_previous = true;
      }
      expect_symbol(";");
    } else if (peek_word("LOCK")) {
      next();
      expect_symbol(":");
      for (;;) {
        const Token& t = expect_ident("RANGE or PREVIOUS");
        const std::string w = upper(t.text);
        if (w == "RANGE") v.lock_range = true;
        else if (w == "PREVIOUS") v.lock_previous = true;
        else fail(t, "expected RANGE or PREVIOUS, found " + describe(t));
        if (!peek_symbol(",")) break;
        next();
      }
      expect_symbol(";");
    } else {
      fail(peek(), "expected RANGE, TERM, METHOD, ACCU, DEFAULT, LOCK or END_DEFUZZIFY, found " + describe(peek()));
    }
  }
  next();
  if (!has_range) infer_range(v.name, v.terms, kw.at, v.minimum, v.maximum);
  kb_.outputs.push_back(std::move(v));
  sort_like_declaration(kb_.outputs, output_order_);
}

}  // namespace frameplan::fuzzy::internal::fcl
