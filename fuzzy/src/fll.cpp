// fuzzylite's FLL, read and written (fll.h). Rules are parsed by the FCL reader: fuzzylite's
// rule language is FCL's condition grammar in lower case, so each block's rules are read as
// one FCL document beside the variables and their locations mapped back to the FLL lines.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "frameplan/fuzzy/fcl.h"
#include "frameplan/fuzzy/fll.h"
#include "text_util.h"

namespace frameplan::fuzzy {
namespace {

using internal::for_each_line;
using internal::trim;
using internal::words_of;

bool parse_number(const std::string& w, double& out) {
  if (w == "nan" || w == "NaN") {
    out = std::nan("");
    return true;
  }
  if (w == "inf" || w == "+inf") {
    out = INFINITY;
    return true;
  }
  if (w == "-inf") {
    out = -INFINITY;
    return true;
  }
  const char* b = w.data();
  const auto [end, ec] = std::from_chars(b, b + w.size(), out);
  return ec == std::errc() && end == b + w.size();
}

struct PendingRule {
  std::string text;
  SourceLocation at;  // of the rule text's first character
};

struct PendingBlock {
  RuleBlock block;
  std::vector<PendingRule> rules;
};

class FllReader {
 public:
  FllReader(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  KnowledgeBase run() {
    kb_.source_file = file_;
    for_each_line(text_, [&](int line, std::string_view raw) {
      const std::size_t hash = raw.find('#');
      if (hash != std::string_view::npos) {
        directive(raw.substr(hash + 1), {line, static_cast<int>(hash) + 1});
        raw = raw.substr(0, hash);
      }
      const std::string_view content = trim(raw);
      if (content.empty()) return;
      const int column = static_cast<int>(content.data() - raw.data()) + 1;
      const std::size_t colon = content.find(':');
      if (colon == std::string_view::npos) fail({line, column}, "expected \"key: value\", found '" + std::string(content) + "'");
      const std::string key(trim(content.substr(0, colon)));
      const std::string_view value = trim(content.substr(colon + 1));
      const int value_column = column + static_cast<int>(value.data() - content.data());
      entry(key, value, {line, column}, {line, value_column});
    });
    close_section();
    for (PendingBlock& b : blocks_) {
      parse_rules(b);
      kb_.rule_blocks.push_back(std::move(b.block));
    }
    kb_.validate();
    return std::move(kb_);
  }

 private:
  enum class Section { kNone, kEngine, kInput, kOutput, kRuleBlock };

  [[noreturn]] void fail(SourceLocation at, const std::string& message) const {
    throw InputError(file_, at, message);
  }

  void directive(std::string_view comment, SourceLocation at) {
    comment = trim(comment);
    constexpr std::string_view kPrefix = "frameplan:";
    if (comment.substr(0, kPrefix.size()) != kPrefix) return;
    const std::string_view d = trim(comment.substr(kPrefix.size()));
    if (d == "chaining crisp") {
      kb_.chaining = Chaining::kCrisp;
    } else if (d == "chaining activation") {
      kb_.chaining = Chaining::kActivation;
    } else {
      fail(at, "unknown frameplan directive '" + std::string(d) +
                   "'; expected 'chaining crisp' or 'chaining activation' (FLL has its own activation key)");
    }
  }

  void close_section() {
    if (section_ == Section::kInput) kb_.inputs.push_back(std::move(input_));
    if (section_ == Section::kOutput) kb_.outputs.push_back(std::move(output_));
    if (section_ == Section::kRuleBlock) blocks_.push_back(std::move(block_));
    input_ = {};
    output_ = {};
    block_ = {};
    section_ = Section::kNone;
  }

  bool boolean(std::string_view value, SourceLocation at) const {
    if (value == "true") return true;
    if (value == "false") return false;
    fail(at, "expected true or false, found '" + std::string(value) + "'");
  }

  double number(const std::string& w, SourceLocation at, const std::string& what) const {
    double v = 0;
    if (!parse_number(w, v)) fail(at, "expected " + what + ", found '" + w + "'");
    return v;
  }

  void range(std::string_view value, SourceLocation at, double& lo, double& hi) const {
    const std::vector<std::string> w = words_of(value);
    if (w.size() != 2) fail(at, "expected a range \"minimum maximum\", found '" + std::string(value) + "'");
    lo = number(w[0], at, "the range's minimum");
    hi = number(w[1], at, "the range's maximum");
  }

  Term term(std::string_view value, SourceLocation at, bool output) const {
    const std::vector<std::string> w = words_of(value);
    if (w.size() < 2) fail(at, "expected \"name Class parameters...\", found '" + std::string(value) + "'");
    Term t;
    t.name = w[0];
    t.location = at;
    std::vector<double> p;
    for (std::size_t i = 2; i < w.size(); ++i) p.push_back(number(w[i], at, "a parameter of term " + t.name));
    if (w[1] == "Constant") {
      if (!output || p.size() != 1) {
        fail(at, "a Constant term is read as a singleton, and only in an output variable (one parameter)");
      }
      t.shape = TermShape::kSingleton;
      t.parameters = p;
      return t;
    }
    const std::optional<TermShape> shape = w[1] == "Discrete" ? std::optional<TermShape>(TermShape::kDiscrete)
                                                              : shape_from_name(w[1], nullptr);
    if (!shape || *shape == TermShape::kSingleton) {
      fail(at, "unknown term class '" + w[1] + "'; expected one of fuzzylite's (Triangle, Trapezoid, Discrete, ...)");
    }
    t.shape = *shape;
    const int n = shape_parameter_count(t.shape);
    if (t.shape == TermShape::kDiscrete) {
      if (p.size() % 2 == 1) {  // fuzzylite: an odd count ends with the height
        t.height = p.back();
        p.pop_back();
      }
    } else if (static_cast<int>(p.size()) == n + 1) {
      t.height = p.back();
      p.pop_back();
    } else if (static_cast<int>(p.size()) != n) {
      fail(at, "term " + t.name + ": " + w[1] + " takes " + std::to_string(n) + " parameters (and an optional height), found " +
                   std::to_string(p.size()));
    }
    t.parameters = p;
    return t;
  }

  Activation activation(std::string_view value, SourceLocation at) const {
    if (const std::optional<Activation> a = parse_activation(value)) return *a;
    fail(at, "expected General, First N T, Last N T, Highest N, Lowest N, Proportional or Threshold OP T, found '" +
                 std::string(value) + "'");
  }

  void entry(const std::string& key, std::string_view value, SourceLocation key_at, SourceLocation at) {
    if (key == "Engine" || key == "InputVariable" || key == "OutputVariable" || key == "RuleBlock") {
      close_section();
      const std::string name(value);
      if (key == "Engine") {
        section_ = Section::kEngine;
        kb_.name = name;
      } else if (key == "InputVariable") {
        section_ = Section::kInput;
        input_.name = name;
        input_.location = key_at;
      } else if (key == "OutputVariable") {
        section_ = Section::kOutput;
        output_.name = name;
        output_.location = key_at;
      } else {
        section_ = Section::kRuleBlock;
        block_.block.name = name;
        block_.block.location = key_at;
      }
      return;
    }
    if (key == "description") return;
    if (key == "enabled") {
      if (!boolean(value, at)) fail(at, "a disabled " + section_name() + " is not supported");
      return;
    }
    switch (section_) {
      case Section::kNone:
        fail(key_at, "expected Engine:, InputVariable:, OutputVariable: or RuleBlock: before '" + key + "'");
      case Section::kEngine:
        fail(key_at, "unknown key '" + key + "' in Engine; expected description or a section");
      case Section::kInput:
        if (key == "range") {
          range(value, at, input_.minimum, input_.maximum);
        } else if (key == "lock-range") {
          boolean(value, at);  // inputs are clamped to their range either way (engine.h)
        } else if (key == "term") {
          input_.terms.push_back(term(value, at, false));
        } else {
          fail(key_at, "unknown key '" + key + "' in InputVariable; expected range, lock-range, term");
        }
        return;
      case Section::kOutput:
        if (key == "range") {
          range(value, at, output_.minimum, output_.maximum);
        } else if (key == "lock-range") {
          output_.lock_range = boolean(value, at);
        } else if (key == "lock-previous") {
          output_.lock_previous = boolean(value, at);
        } else if (key == "default") {
          output_.default_value = number(std::string(value), at, "a default value (a number or nan)");
        } else if (key == "aggregation") {
          if (value == "none") {
            output_.accumulation = SNorm::kUnboundedSum;  // fuzzylite adds activations without one
          } else if (const auto s = parse_snorm(value)) {
            output_.accumulation = *s;
          } else {
            fail(at, "unknown aggregation '" + std::string(value) + "'; expected an s-norm (Maximum, AlgebraicSum, ...) or none");
          }
        } else if (key == "defuzzifier") {
          const std::vector<std::string> w = words_of(value);
          const auto d = w.empty() ? std::nullopt : parse_defuzzifier(w[0]);
          if (!d) fail(at, "unknown defuzzifier '" + std::string(value) + "'");
          output_.method = *d;  // a resolution or WeightedAverage type after it is not needed
        } else if (key == "term") {
          output_.terms.push_back(term(value, at, true));
        } else {
          fail(key_at, "unknown key '" + key +
                           "' in OutputVariable; expected range, lock-range, aggregation, defuzzifier, default, "
                           "lock-previous, term");
        }
        return;
      case Section::kRuleBlock:
        if (key == "conjunction" || key == "implication") {
          if (value == "none") return;
          const auto t = parse_tnorm(value);
          if (!t) fail(at, "unknown t-norm '" + std::string(value) + "'");
          (key == "conjunction" ? block_.block.conjunction : block_.block.implication) = *t;
        } else if (key == "disjunction") {
          if (value == "none") return;
          const auto s = parse_snorm(value);
          if (!s) fail(at, "unknown s-norm '" + std::string(value) + "'");
          block_.block.disjunction = *s;
        } else if (key == "activation") {
          if (value != "none") block_.block.activation = activation(value, at);
        } else if (key == "rule") {
          block_.rules.push_back({std::string(value), at});
        } else {
          fail(key_at, "unknown key '" + key +
                           "' in RuleBlock; expected conjunction, disjunction, implication, activation, rule");
        }
        return;
    }
  }

  std::string section_name() const {
    switch (section_) {
      case Section::kInput: return "input variable";
      case Section::kOutput: return "output variable";
      case Section::kRuleBlock: return "rule block";
      default: return "engine";
    }
  }

  // The block's rules read by the FCL reader, one per line of an FCL document holding the
  // variables read so far; errors and locations mapped back to the FLL lines.
  void parse_rules(PendingBlock& b) {
    if (b.rules.empty()) return;
    KnowledgeBase vars;
    vars.name = "fll";
    vars.inputs = kb_.inputs;
    vars.outputs = kb_.outputs;
    vars.chaining = kb_.chaining;
    std::string fcl = write_fcl(vars);
    const std::size_t end = fcl.rfind("END_FUNCTION_BLOCK");
    const int first_line = static_cast<int>(std::count(fcl.begin(), fcl.begin() + static_cast<long>(end), '\n')) + 2;
    // Every rule's text starts at the same column: "RULE n : " padded to one width.
    const std::size_t width = 5 + std::to_string(b.rules.size()).size() + 3;
    std::string rules = "RULEBLOCK r\n";
    for (std::size_t i = 0; i < b.rules.size(); ++i) {
      std::string prefix = "RULE " + std::to_string(i + 1) + " : ";
      prefix.resize(width, ' ');
      rules += prefix + b.rules[i].text + ";\n";
    }
    rules += "END_RULEBLOCK\n";
    fcl.insert(end, rules);
    const auto map = [&](SourceLocation l) -> SourceLocation {
      const int r = l.line - first_line;
      if (r < 0 || r >= static_cast<int>(b.rules.size())) return b.block.location;
      const SourceLocation at = b.rules[static_cast<std::size_t>(r)].at;
      return {at.line, at.column + std::max(0, l.column - 1 - static_cast<int>(width))};
    };
    KnowledgeBase parsed;
    try {
      parsed = read_fcl(fcl, file_);
    } catch (const InputError& e) {
      throw InputError(file_, map({e.line(), e.column()}), e.message());
    }
    for (Rule& rule : parsed.rule_blocks.front().rules) {
      const int r = rule.location.line - first_line;
      rule.number = r + 1;
      rule.location = map(rule.location);
      for (Condition& c : rule.conditions) c.location = map(c.location);
      for (Conclusion& c : rule.conclusions) c.location = map(c.location);
      b.block.rules.push_back(std::move(rule));
    }
  }

  std::string_view text_;
  const std::string& file_;
  KnowledgeBase kb_;
  Section section_ = Section::kNone;
  InputVariable input_;
  OutputVariable output_;
  PendingBlock block_;
  std::vector<PendingBlock> blocks_;
};

void write_fll_term(const Term& t, std::ostringstream& out) {
  out << "  term: " << t.name << ' ';
  if (t.shape == TermShape::kSingleton) {
    out << "Constant " << format_number(t.parameters[0]) << '\n';
    return;
  }
  out << shape_name(t.shape);
  for (double p : t.parameters) out << ' ' << format_number(p);
  if (t.height != 1.0) out << ' ' << format_number(t.height);
  out << '\n';
}

// A condition in fuzzylite's rule language, where NOT is a hedge on one term.
void write_fll_condition(const KnowledgeBase& kb, const RuleBlock& block, const Rule& rule, int node,
                         std::ostringstream& out, bool parenthesize, bool negate) {
  const Condition& c = rule.conditions[static_cast<std::size_t>(node)];
  switch (c.kind) {
    case Condition::Kind::kIs:
      out << c.variable << " is ";
      if (negate) out << "not ";
      for (Hedge h : c.hedges) out << fcl_name(h) << ' ';
      out << c.term;
      return;
    case Condition::Kind::kNot: {
      const Condition& inner = rule.conditions[static_cast<std::size_t>(c.left)];
      if (inner.kind != Condition::Kind::kIs && inner.kind != Condition::Kind::kNot) {
        throw InputError(kb.source_file, rule.location,
                         "FLL cannot say NOT of a compound condition (fuzzylite's 'not' is a hedge on one "
                         "term): rule " + std::to_string(rule.number) + " of block " + block.name);
      }
      write_fll_condition(kb, block, rule, c.left, out, parenthesize, !negate);
      return;
    }
    case Condition::Kind::kAnd:
    case Condition::Kind::kOr: {
      if (negate) {
        throw InputError(kb.source_file, rule.location,
                         "FLL cannot say NOT of a compound condition: rule " + std::to_string(rule.number) +
                             " of block " + block.name);
      }
      if (parenthesize) out << '(';
      const Condition& left = rule.conditions[static_cast<std::size_t>(c.left)];
      const Condition& right = rule.conditions[static_cast<std::size_t>(c.right)];
      const bool left_binary = left.kind == Condition::Kind::kAnd || left.kind == Condition::Kind::kOr;
      const bool right_binary = right.kind == Condition::Kind::kAnd || right.kind == Condition::Kind::kOr;
      write_fll_condition(kb, block, rule, c.left, out, left_binary && left.kind != c.kind, false);
      out << (c.kind == Condition::Kind::kAnd ? " and " : " or ");
      write_fll_condition(kb, block, rule, c.right, out, right_binary, false);
      if (parenthesize) out << ')';
      return;
    }
  }
}

// fuzzylite's spelling: the method capitalised ("Highest 2").
std::string fll_activation(const Activation& a) {
  std::string text = activation_text(a);
  text[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(text[0])));
  return text;
}

}  // namespace

KnowledgeBase read_fll(std::string_view text, const std::string& file) { return FllReader(text, file).run(); }

std::string write_fll(const KnowledgeBase& kb) {
  kb.validate();
  std::ostringstream out;
  out << "Engine: " << (kb.name.empty() ? "frameplan" : kb.name) << '\n';
  if (kb.chaining == Chaining::kCrisp) out << "# frameplan: chaining crisp\n";
  for (const InputVariable& v : kb.inputs) {
    out << "InputVariable: " << v.name << "\n  enabled: true\n  range: " << format_number(v.minimum) << ' '
        << format_number(v.maximum) << "\n  lock-range: false\n";
    for (const Term& t : v.terms) write_fll_term(t, out);
  }
  for (const OutputVariable& v : kb.outputs) {
    out << "OutputVariable: " << v.name << "\n  enabled: true\n  range: " << format_number(v.minimum) << ' '
        << format_number(v.maximum) << "\n  lock-range: " << (v.lock_range ? "true" : "false")
        << "\n  aggregation: " << fuzzylite_name(kb.accumulation_of(v)) << "\n  defuzzifier: "
        << fuzzylite_name(v.method)
        << (v.method == Defuzzifier::kWeightedAverage || v.method == Defuzzifier::kWeightedSum ? " Automatic" : "")
        << "\n  default: " << format_number(v.default_value)
        << "\n  lock-previous: " << (v.lock_previous ? "true" : "false") << '\n';
    for (const Term& t : v.terms) write_fll_term(t, out);
  }
  for (std::size_t b = 0; b < kb.rule_blocks.size(); ++b) {
    const RuleBlock& block = kb.rule_blocks[b];
    out << "RuleBlock: " << block.name << "\n  enabled: true\n  conjunction: " << fuzzylite_name(block.conjunction)
        << "\n  disjunction: " << fuzzylite_name(block.disjunction)
        << "\n  implication: " << fuzzylite_name(block.implication)
        << "\n  activation: " << fll_activation(block.activation) << '\n';
    for (const Rule& r : block.rules) {
      out << "  rule: if ";
      if (r.root >= 0) write_fll_condition(kb, block, r, r.root, out, false, false);
      out << " then ";
      for (std::size_t i = 0; i < r.conclusions.size(); ++i) {
        out << (i > 0 ? " and " : "") << r.conclusions[i].variable << " is " << r.conclusions[i].term;
      }
      if (r.weight != 1.0) out << " with " << format_number(r.weight);
      out << '\n';
    }
  }
  return out.str();
}

}  // namespace frameplan::fuzzy
