// The FCL reader's lexer: the text to tokens (fcl_lexer.h), each with where it starts;
// comments skipped and frameplan's "// frameplan: ..." directives recorded for the parser.
#include "fcl_lexer.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <string>
#include <system_error>

#include "text_util.h"

namespace frameplan::fuzzy::internal::fcl {


std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

std::vector<Token> Lexer::run() {
  std::vector<Token> tokens;
  for (;;) {
    skip_space_and_comments();
    Token t;
    t.at = {line_, column_};
    if (pos_ >= text_.size()) {
      t.kind = Kind::kEnd;
      tokens.push_back(t);
      return tokens;
    }
    const char c = text_[pos_];
    const char next = pos_ + 1 < text_.size() ? text_[pos_ + 1] : '\0';
    if (std::isdigit(static_cast<unsigned char>(c)) ||
        (c == '.' && std::isdigit(static_cast<unsigned char>(next))) ||
        ((c == '-' || c == '+') && (std::isdigit(static_cast<unsigned char>(next)) || next == '.' ||
                                    starts_with_word(pos_ + 1, "inf")))) {
      lex_number(t);
    } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      const std::size_t start = pos_;
      while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) ||
                                     text_[pos_] == '_' || text_[pos_] == '.')) {
        // A '.' belongs to the identifier only when a name character follows ("cpu.high").
        if (text_[pos_] == '.' && !(pos_ + 1 < text_.size() &&
                                    (std::isalnum(static_cast<unsigned char>(text_[pos_ + 1])) ||
                                     text_[pos_ + 1] == '_')))
          break;
        advance();
      }
      t.kind = Kind::kIdent;
      t.text = std::string(text_.substr(start, pos_ - start));
    } else {
      t.kind = Kind::kSymbol;
      if (c == ':' && next == '=') {
        t.text = ":=";
      } else if (c == '.' && next == '.') {
        t.text = "..";
      } else if (std::string_view(":;(),|").find(c) != std::string_view::npos) {
        t.text = std::string(1, c);
      } else {
        throw InputError(file_, t.at, std::string("unexpected character '") + c + "'");
      }
      for (std::size_t i = 0; i < t.text.size(); ++i) advance();
    }
    tokens.push_back(std::move(t));
  }
}

bool Lexer::starts_with_word(std::size_t at, std::string_view word) const {
  if (at + word.size() > text_.size()) return false;
  for (std::size_t i = 0; i < word.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(text_[at + i])) != word[i]) return false;
  }
  return true;
}

void Lexer::advance() {
  if (text_[pos_] == '\n') {
    ++line_;
    column_ = 1;
  } else {
    ++column_;
  }
  ++pos_;
}

// frameplan's extension, in a line comment other tools skip: "// frameplan: chaining
// crisp" (or "activation"). Any other comment is a comment.
void Lexer::directive(std::string_view comment, SourceLocation at) {
  using internal::trim;
  comment = trim(comment);
  constexpr std::string_view kPrefix = "frameplan:";
  if (comment.substr(0, kPrefix.size()) != kPrefix) return;
  const std::string_view d = trim(comment.substr(kPrefix.size()));
  if (d == "chaining crisp") {
    chaining_ = Chaining::kCrisp;
  } else if (d == "chaining activation") {
    chaining_ = Chaining::kActivation;
  } else if (d.substr(0, 11) == "activation ") {
    activations_.push_back({at, parse_activation(d.substr(11), at)});
  } else {
    throw InputError(file_, at,
                     "unknown frameplan directive '" + std::string(d) +
                         "'; expected 'chaining crisp', 'chaining activation' or 'activation METHOD'");
  }
}

Activation Lexer::parse_activation(std::string_view text, SourceLocation at) const {
  if (const std::optional<Activation> a = fuzzy::parse_activation(text)) return *a;
  throw InputError(file_, at,
                   "expected an activation method: general, first N [T], last N [T], highest N, lowest N, "
                   "proportional or threshold OP T (OP one of < <= == != >= >, T in [0, 1]), got '" +
                       std::string(text) + "'");
}

void Lexer::skip_space_and_comments() {
  while (pos_ < text_.size()) {
    const char c = text_[pos_];
    const char next = pos_ + 1 < text_.size() ? text_[pos_ + 1] : '\0';
    if (std::isspace(static_cast<unsigned char>(c))) {
      advance();
    } else if ((c == '/' && next == '/') || c == '#') {
      const SourceLocation at{line_, column_};
      const std::size_t begin = pos_ + (c == '#' ? 1 : 2);
      while (pos_ < text_.size() && text_[pos_] != '\n') advance();
      directive(text_.substr(begin, pos_ - begin), at);
    } else if ((c == '(' && next == '*') || (c == '/' && next == '*')) {
      const SourceLocation at{line_, column_};
      const char close = c == '(' ? ')' : '/';
      advance();
      advance();
      for (;;) {
        if (pos_ + 1 >= text_.size()) throw InputError(file_, at, "unterminated comment");
        if (text_[pos_] == '*' && text_[pos_ + 1] == close) {
          advance();
          advance();
          break;
        }
        advance();
      }
    } else {
      return;
    }
  }
}

void Lexer::lex_number(Token& t) {
  const std::size_t start = pos_;
  bool negative = false;
  if (text_[pos_] == '-' || text_[pos_] == '+') {
    negative = text_[pos_] == '-';
    advance();
  }
  if (starts_with_word(pos_, "inf")) {
    const std::size_t n = starts_with_word(pos_, "infinity") ? 8 : 3;
    for (std::size_t i = 0; i < n; ++i) advance();
    t.kind = Kind::kNumber;
    t.number = negative ? -INFINITY : INFINITY;
    t.text = std::string(text_.substr(start, pos_ - start));
    return;
  }
  const std::size_t digits = pos_;
  while (pos_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_]))) advance();
  if (pos_ + 1 < text_.size() && text_[pos_] == '.' && text_[pos_ + 1] != '.') {
    advance();
    while (pos_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_]))) advance();
  } else if (pos_ + 1 == text_.size() && text_[pos_] == '.') {
    advance();
  }
  if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
    std::size_t look = pos_ + 1;
    if (look < text_.size() && (text_[look] == '+' || text_[look] == '-')) ++look;
    if (look < text_.size() && std::isdigit(static_cast<unsigned char>(text_[look]))) {
      while (pos_ < look) advance();
      while (pos_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_]))) advance();
    }
  }
  const std::string_view body = text_.substr(digits, pos_ - digits);
  double value = 0.0;
  const auto result = std::from_chars(body.data(), body.data() + body.size(), value);
  if (result.ec == std::errc::result_out_of_range) {
    value = INFINITY;
  } else if (result.ec != std::errc() || result.ptr != body.data() + body.size()) {
    throw InputError(file_, t.at, "malformed number '" + std::string(text_.substr(start, pos_ - start)) + "'");
  }
  t.kind = Kind::kNumber;
  t.number = negative ? -value : value;
  t.text = std::string(text_.substr(start, pos_ - start));
}

}  // namespace frameplan::fuzzy::internal::fcl
