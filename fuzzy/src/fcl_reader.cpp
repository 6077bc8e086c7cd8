// The FCL reader (frameplan/fuzzy/fcl.h): IEC 61131-7 Fuzzy Control Language text to a
// validated KnowledgeBase. Lexing is in fcl_lexer.cpp; the parser (fcl_parser.h) reads the
// FUNCTION_BLOCK here, with its token helpers, and the blocks in fcl_variables.cpp and
// fcl_rules.cpp.
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "fcl_lexer.h"
#include "fcl_parser.h"
#include "frameplan/fuzzy/fcl.h"

namespace frameplan::fuzzy {
namespace internal::fcl {


KnowledgeBase Parser::run() {
  kb_.source_file = file_;
  expect_word("FUNCTION_BLOCK");
  if (peek().kind == Kind::kIdent && !is_section(peek())) kb_.name = next().text;
  for (;;) {
    const Token& t = peek();
    if (t.kind == Kind::kEnd) fail(t, "expected END_FUNCTION_BLOCK before the end of the file");
    const std::string w = t.kind == Kind::kIdent ? upper(t.text) : "";
    if (w == "END_FUNCTION_BLOCK") {
      next();
      break;
    }
    if (w == "VAR_INPUT" || w == "VAR_OUTPUT") {
      parse_var(w == "VAR_INPUT");
    } else if (w == "FUZZIFY") {
      parse_fuzzify();
    } else if (w == "DEFUZZIFY") {
      parse_defuzzify();
    } else if (w == "RULEBLOCK") {
      parse_ruleblock();
    } else {
      fail(t, "expected VAR_INPUT, VAR_OUTPUT, FUZZIFY, DEFUZZIFY, RULEBLOCK or END_FUNCTION_BLOCK, found " +
                  describe(t));
    }
  }
  if (peek().kind != Kind::kEnd) fail(peek(), "unexpected " + describe(peek()) + " after END_FUNCTION_BLOCK");
  for (const auto& [name, at] : declared_inputs_) {
    if (!defined_.count(name)) fail(at, "input variable '" + name + "' has no FUZZIFY block");
  }
  for (const auto& [name, at] : declared_outputs_) {
    if (!defined_.count(name)) fail(at, "output variable '" + name + "' has no DEFUZZIFY block");
  }
  for (const auto& [at, activation] : activations_) {
    if (claimed_.count(at.line) == 0) fail(at, "an activation directive outside any RULEBLOCK");
  }
  kb_.validate();
  return std::move(kb_);
}

bool Parser::is_section(const Token& t) {
  const std::string w = upper(t.text);
  return w == "VAR_INPUT" || w == "VAR_OUTPUT" || w == "FUZZIFY" || w == "DEFUZZIFY" ||
         w == "RULEBLOCK" || w == "END_FUNCTION_BLOCK";
}

std::string Parser::describe(const Token& t) {
  switch (t.kind) {
    case Kind::kEnd: return "the end of the file";
    case Kind::kNumber: return "number " + t.text;
    case Kind::kSymbol: return "'" + t.text + "'";
    case Kind::kIdent: return "'" + t.text + "'";
  }
  return "?";
}

const Token& Parser::expect_word(std::string_view w) {
  if (!peek_word(w)) fail(peek(), "expected " + std::string(w) + ", found " + describe(peek()));
  return next();
}
const Token& Parser::expect_symbol(std::string_view s) {
  if (!peek_symbol(s)) fail(peek(), "expected '" + std::string(s) + "', found " + describe(peek()));
  return next();
}
const Token& Parser::expect_ident(const std::string& what) {
  if (peek().kind != Kind::kIdent) fail(peek(), "expected " + what + ", found " + describe(peek()));
  return next();
}
double Parser::expect_number(const std::string& what) {
  const Token& t = peek();
  if (t.kind == Kind::kNumber) return next().number;
  if (t.kind == Kind::kIdent && upper(t.text) == "NAN") {
    next();
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (t.kind == Kind::kIdent && (upper(t.text) == "INF" || upper(t.text) == "INFINITY")) {
    next();
    return INFINITY;
  }
  fail(t, "expected " + what + ", found " + describe(t));
}

}  // namespace internal::fcl


KnowledgeBase read_fcl(std::string_view text, const std::string& file) {
  internal::fcl::Lexer lexer(text, file);
  std::vector<internal::fcl::Token> tokens = lexer.run();
  internal::fcl::Parser parser(std::move(tokens), file, lexer.chaining(), lexer.activations());
  return parser.run();
}

KnowledgeBase read_fcl_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, {}, "cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return read_fcl(text.str(), path);
}

}  // namespace frameplan::fuzzy
