#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "frameplan/fuzzy/fcl.h"
#include "text_util.h"

namespace frameplan::fuzzy {
namespace {

enum class Kind { kIdent, kNumber, kSymbol, kEnd };

struct Token {
  Kind kind = Kind::kEnd;
  std::string text;
  double number = 0.0;
  SourceLocation at;
};

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

class Lexer {
 public:
  Lexer(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  std::vector<Token> run() {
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

 private:
  bool starts_with_word(std::size_t at, std::string_view word) const {
    if (at + word.size() > text_.size()) return false;
    for (std::size_t i = 0; i < word.size(); ++i) {
      if (std::tolower(static_cast<unsigned char>(text_[at + i])) != word[i]) return false;
    }
    return true;
  }

  void advance() {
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
  void directive(std::string_view comment, SourceLocation at) {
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

  Activation parse_activation(std::string_view text, SourceLocation at) const {
    if (const std::optional<Activation> a = fuzzy::parse_activation(text)) return *a;
    throw InputError(file_, at,
                     "expected an activation method: general, first N [T], last N [T], highest N, lowest N, "
                     "proportional or threshold OP T (OP one of < <= == != >= >, T in [0, 1]), got '" +
                         std::string(text) + "'");
  }

 public:
  std::optional<Chaining> chaining() const { return chaining_; }
  // Each `// frameplan: activation ...` line, where it was: the parser gives it to the
  // rule block it lies in.
  const std::vector<std::pair<SourceLocation, Activation>>& activations() const { return activations_; }

 private:
  std::optional<Chaining> chaining_;
  std::vector<std::pair<SourceLocation, Activation>> activations_;

  void skip_space_and_comments() {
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

  void lex_number(Token& t) {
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

  std::string_view text_;
  const std::string& file_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int column_ = 1;
};

bool is_keyword(const std::string& upper_text) {
  static const std::set<std::string> kKeywords = {
      "IF", "THEN", "AND", "OR", "NOT", "IS", "WITH", "RULE", "END_RULEBLOCK", "END_FUZZIFY",
      "END_DEFUZZIFY", "END_VAR", "END_FUNCTION_BLOCK", "TERM", "RANGE", "METHOD", "ACCU",
      "DEFAULT", "LOCK", "ACT"};
  return kKeywords.count(upper_text) != 0;
}

class Parser {
 public:
  Parser(std::vector<Token> tokens, const std::string& file, std::optional<Chaining> chaining,
         std::vector<std::pair<SourceLocation, Activation>> activations)
      : t_(std::move(tokens)), file_(file), activations_(std::move(activations)) {
    if (chaining) kb_.chaining = *chaining;
  }

  KnowledgeBase run() {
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

 private:
  static bool is_section(const Token& t) {
    const std::string w = upper(t.text);
    return w == "VAR_INPUT" || w == "VAR_OUTPUT" || w == "FUZZIFY" || w == "DEFUZZIFY" ||
           w == "RULEBLOCK" || w == "END_FUNCTION_BLOCK";
  }

  static std::string describe(const Token& t) {
    switch (t.kind) {
      case Kind::kEnd: return "the end of the file";
      case Kind::kNumber: return "number " + t.text;
      case Kind::kSymbol: return "'" + t.text + "'";
      case Kind::kIdent: return "'" + t.text + "'";
    }
    return "?";
  }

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

  const Token& expect_word(std::string_view w) {
    if (!peek_word(w)) fail(peek(), "expected " + std::string(w) + ", found " + describe(peek()));
    return next();
  }
  const Token& expect_symbol(std::string_view s) {
    if (!peek_symbol(s)) fail(peek(), "expected '" + std::string(s) + "', found " + describe(peek()));
    return next();
  }
  const Token& expect_ident(const std::string& what) {
    if (peek().kind != Kind::kIdent) fail(peek(), "expected " + what + ", found " + describe(peek()));
    return next();
  }
  double expect_number(const std::string& what) {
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

  void parse_var(bool input) {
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

  void parse_range(double& lo, double& hi) {
    next();
    expect_symbol(":=");
    expect_symbol("(");
    lo = expect_number("the range minimum");
    expect_symbol("..");
    hi = expect_number("the range maximum");
    expect_symbol(")");
    expect_symbol(";");
  }

  Term parse_term() {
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
      while (peek().kind == Kind::kNumber || peek_word("NAN") || peek_word("INF")) values.push_back(expect_number("a parameter"));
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

  void check_term_name(const std::vector<Term>& terms, const Term& term, const std::string& variable) const {
    for (const Term& t : terms) {
      if (t.name == term.name)
        fail(term.location, "duplicate term '" + term.name + "' in variable '" + variable + "'");
    }
  }

  // The variable a FUZZIFY (input) or DEFUZZIFY (output) block names: declared on that
  // side, and given one block only.
  const Token& expect_block_variable(bool input) {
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
  bool parse_range_or_term(Variable& v, bool& has_range) {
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

  void parse_fuzzify() {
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
  void infer_range(const std::string& name, const std::vector<Term>& terms, SourceLocation at, double& lo,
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

  template <typename V>
  static void sort_like_declaration(std::vector<V>& vars, const std::vector<std::string>& order) {
    std::stable_sort(vars.begin(), vars.end(), [&](const V& a, const V& b) {
      return std::find(order.begin(), order.end(), a.name) < std::find(order.begin(), order.end(), b.name);
    });
  }

  SNorm parse_snorm_value(const std::string& what) {
    const Token& t = expect_ident(what);
    const auto s = parse_snorm(t.text);
    if (!s) fail(t, "unknown s-norm '" + t.text + "' (expected MAX, ASUM, BSUM, DSUM, ESUM, HSUM, NMAX, NSUM or UMAX)");
    return *s;
  }
  TNorm parse_tnorm_value(const std::string& what) {
    const Token& t = expect_ident(what);
    const auto s = parse_tnorm(t.text);
    if (!s) fail(t, "unknown t-norm '" + t.text + "' (expected MIN, PROD, BDIF, DPROD, EPROD, HPROD or NMIN)");
    return *s;
  }

  void parse_defuzzify() {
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

  void parse_ruleblock() {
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

  Rule parse_rule(const RuleBlock& block) {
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

  int add(Condition c) {
    rule_->conditions.push_back(std::move(c));
    return static_cast<int>(rule_->conditions.size()) - 1;
  }

  int parse_or() {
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

  int parse_and() {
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

  int parse_unary() {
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

  int parse_atom() {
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

}  // namespace

KnowledgeBase read_fcl(std::string_view text, const std::string& file) {
  Lexer lexer(text, file);
  std::vector<Token> tokens = lexer.run();
  Parser parser(std::move(tokens), file, lexer.chaining(), lexer.activations());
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
