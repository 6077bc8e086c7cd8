// Internal: the FCL reader's tokens and lexer (fcl_lexer.cpp), and the parser over them
// (fcl_parser.h). Tokens carry their source location for the error messages.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "frameplan/fuzzy/errors.h"
#include "frameplan/fuzzy/knowledge_base.h"

namespace frameplan::fuzzy::internal::fcl {

enum class Kind { kIdent, kNumber, kSymbol, kEnd };

struct Token {
  Kind kind = Kind::kEnd;
  std::string text;
  double number = 0.0;
  SourceLocation at;
};

// Upper-cased ASCII (FCL keywords compare without regard to case).
std::string upper(std::string_view s);

// IEC 61131-7 FCL text to tokens: identifiers (with dotted names such as "cpu.high"),
// numbers (with inf and infinity), the symbols := .. : ; ( ) , |; comments skipped, and
// frameplan's directives in line comments recorded.
class Lexer {
 public:
  Lexer(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  std::vector<Token> run();

  std::optional<Chaining> chaining() const { return chaining_; }
  // Each `// frameplan: activation ...` line, where it was: the parser gives it to the
  // rule block it lies in.
  const std::vector<std::pair<SourceLocation, Activation>>& activations() const { return activations_; }

 private:
  bool starts_with_word(std::size_t at, std::string_view word) const;
  void advance();
  void directive(std::string_view comment, SourceLocation at);
  Activation parse_activation(std::string_view text, SourceLocation at) const;
  void skip_space_and_comments();
  void lex_number(Token& t);

  std::optional<Chaining> chaining_;
  std::vector<std::pair<SourceLocation, Activation>> activations_;
  std::string_view text_;
  const std::string& file_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int column_ = 1;
};

}  // namespace frameplan::fuzzy::internal::fcl
