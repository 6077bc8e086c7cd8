// Internal: the FCL reader's parser, over the lexer's tokens (fcl_lexer.h). Its members are
// defined by concept: the FUNCTION_BLOCK and the token helpers (fcl_reader.cpp), the
// variables' VAR_INPUT / VAR_OUTPUT, FUZZIFY and DEFUZZIFY blocks and their terms
// (fcl_variables.cpp), and RULEBLOCK with its rules and conditions (fcl_rules.cpp).
#pragma once

#include <algorithm>
#include <cstddef>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fcl_lexer.h"
#include "frameplan/fuzzy/errors.h"
#include "frameplan/fuzzy/knowledge_base.h"

namespace frameplan::fuzzy::internal::fcl {

class Parser {
 public:
  Parser(std::vector<Token> tokens, const std::string& file, std::optional<Chaining> chaining,
         std::vector<std::pair<SourceLocation, Activation>> activations)
      : t_(std::move(tokens)), file_(file), activations_(std::move(activations)) {
    if (chaining) kb_.chaining = *chaining;
  }

  KnowledgeBase run();

 private:
  // ---- Tokens (fcl_reader.cpp). ----
  static bool is_section(const Token& t);
  static std::string describe(const Token& t);

  [[noreturn]] void fail(const Token& t, const std::string& message) const { fail(t.at, message); }
  [[noreturn]] void fail(SourceLocation at, const std::string& message) const {
    throw InputError(file_, at, message);
  }

  const Token& peek(std::size_t ahead = 0) const { return t_[std::min(i_ + ahead, t_.size() - 1)]; }
  const Token& next() {
    const Token& t = t_[i_];
    if (i_ + 1 < t_.size()) ++i_;
    return t;
  }
  bool peek_word(std::string_view w, std::size_t ahead = 0) const {
    return peek(ahead).kind == Kind::kIdent && upper(peek(ahead).text) == w;
  }
  bool peek_symbol(std::string_view s) const { return peek().kind == Kind::kSymbol && peek().text == s; }

  const Token& expect_word(std::string_view w);
  const Token& expect_symbol(std::string_view s);
  const Token& expect_ident(const std::string& what);
  double expect_number(const std::string& what);

  // ---- Variables (fcl_variables.cpp). ----
  void parse_var(bool input);
  void parse_range(double& lo, double& hi);
  Term parse_term();
  void check_term_name(const std::vector<Term>& terms, const Term& term, const std::string& variable) const;
  const Token& expect_block_variable(bool input);
  template <typename Variable>
  bool parse_range_or_term(Variable& v, bool& has_range);
  void parse_fuzzify();
  void infer_range(const std::string& name, const std::vector<Term>& terms, SourceLocation at, double& lo,
                   double& hi) const;
  SNorm parse_snorm_value(const std::string& what);
  TNorm parse_tnorm_value(const std::string& what);
  void parse_defuzzify();

  // ---- Rules (fcl_rules.cpp). ----
  void parse_ruleblock();
  Rule parse_rule(const RuleBlock& block);
  int add(Condition c);
  int parse_or();
  int parse_and();
  int parse_unary();
  int parse_atom();

  std::vector<Token> t_;
  const std::string& file_;
  std::size_t i_ = 0;
  KnowledgeBase kb_;
  std::map<std::string, SourceLocation> declared_inputs_, declared_outputs_;
  std::vector<std::string> input_order_, output_order_;
  std::set<std::string> defined_;
  std::vector<std::pair<SourceLocation, Activation>> activations_;
  std::set<int> claimed_;  // lines of the activation directives given to a block
  bool block_has_activation_ = false;
  Rule* rule_ = nullptr;
  int depth_ = 0;
};

}  // namespace frameplan::fuzzy::internal::fcl
