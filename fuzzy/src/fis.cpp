// MATLAB's FIS (Fuzzy Logic Toolbox, Mamdani), read and written (fll.h), and reading a
// knowledge base by its file's extension.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "frameplan/fuzzy/fcl.h"
#include "frameplan/fuzzy/fll.h"
#include "text_util.h"

namespace frameplan::fuzzy {
namespace {

using internal::for_each_line;
using internal::trim;

// MATLAB's membership functions: fuzzylite's shape, and for each of fuzzylite's parameters
// the index of MATLAB's parameter that goes there.
struct MfType {
  const char* matlab;
  TermShape shape;
  std::vector<int> order;
};
const std::vector<MfType>& mf_types() {
  static const std::vector<MfType> kTypes = {
      {"trimf", TermShape::kTriangle, {0, 1, 2}},
      {"trapmf", TermShape::kTrapezoid, {0, 1, 2, 3}},
      {"gaussmf", TermShape::kGaussian, {1, 0}},               // [sigma c]
      {"gauss2mf", TermShape::kGaussianProduct, {1, 0, 3, 2}},  // [sig1 c1 sig2 c2]
      {"gbellmf", TermShape::kBell, {2, 0, 1}},                 // [width slope center]
      {"sigmf", TermShape::kSigmoid, {1, 0}},                   // [slope inflection]
      {"dsigmf", TermShape::kSigmoidDifference, {1, 0, 2, 3}},  // [a1 c1 a2 c2]
      {"psigmf", TermShape::kSigmoidProduct, {1, 0, 2, 3}},     // [a1 c1 a2 c2]
      {"pimf", TermShape::kPiShape, {0, 1, 2, 3}},
      {"smf", TermShape::kSShape, {0, 1}},
      {"zmf", TermShape::kZShape, {0, 1}},
  };
  return kTypes;
}

std::optional<TNorm> fis_tnorm(std::string_view name) {
  if (name == "min") return TNorm::kMinimum;
  if (name == "prod") return TNorm::kAlgebraicProduct;
  return parse_tnorm(name);
}
std::optional<SNorm> fis_snorm(std::string_view name) {
  if (name == "max") return SNorm::kMaximum;
  if (name == "probor") return SNorm::kAlgebraicSum;
  if (name == "sum") return SNorm::kUnboundedSum;
  return parse_snorm(name);
}
std::string fis_name(TNorm t) {
  if (t == TNorm::kMinimum) return "min";
  if (t == TNorm::kAlgebraicProduct) return "prod";
  return std::string(fuzzylite_name(t));
}
std::string fis_name(SNorm s) {
  if (s == SNorm::kMaximum) return "max";
  if (s == SNorm::kAlgebraicSum) return "probor";
  if (s == SNorm::kUnboundedSum) return "sum";
  return std::string(fuzzylite_name(s));
}
std::optional<Defuzzifier> fis_defuzzifier(std::string_view name) {
  if (name == "centroid") return Defuzzifier::kCentroid;
  if (name == "bisector") return Defuzzifier::kBisector;
  if (name == "mom") return Defuzzifier::kMeanOfMaximum;
  if (name == "som") return Defuzzifier::kSmallestOfMaximum;
  if (name == "lom") return Defuzzifier::kLargestOfMaximum;
  return std::nullopt;
}
std::string fis_name(Defuzzifier d) {
  switch (d) {
    case Defuzzifier::kCentroid: return "centroid";
    case Defuzzifier::kBisector: return "bisector";
    case Defuzzifier::kMeanOfMaximum: return "mom";
    case Defuzzifier::kSmallestOfMaximum: return "som";
    case Defuzzifier::kLargestOfMaximum: return "lom";
    default: return "";
  }
}

class FisReader {
 public:
  FisReader(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  KnowledgeBase run() {
    kb_.source_file = file_;
    std::string section;
    for_each_line(text_, [&](int line, std::string_view raw) {
      const std::string_view content = trim(raw);
      const int column = static_cast<int>(content.data() - raw.data()) + 1;
      const SourceLocation at{line, column};
      if (content.empty() || content.front() == '%' || content.front() == '#') return;
      if (content.front() == '[') {
        if (content.back() != ']') fail(at, "expected a section [Name]");
        section = std::string(content.substr(1, content.size() - 2));
        open_section(section, at);
      } else if (section == "Rules") {
        rule(content, at);
      } else {
        const std::size_t eq = content.find('=');
        if (eq == std::string_view::npos) fail(at, "expected Key=Value, found '" + std::string(content) + "'");
        entry(section, std::string(trim(content.substr(0, eq))), trim(content.substr(eq + 1)), at);
      }
    });
    if (kb_.rule_blocks.empty()) kb_.rule_blocks.push_back(block_);
    else kb_.rule_blocks.front() = block_;
    for (OutputVariable& o : kb_.outputs) {
      o.method = method_;
      o.accumulation = aggregation_;
    }
    if (type_ != "mamdani") fail({}, "expected Type='mamdani' in [System] (Sugeno systems are not read)");
    kb_.validate();
    return std::move(kb_);
  }

 private:
  [[noreturn]] void fail(SourceLocation at, const std::string& message) const { throw InputError(file_, at, message); }

  static std::string quoted(std::string_view v) {
    v = trim(v);
    if (v.size() >= 2 && v.front() == '\'' && v.back() == '\'') return std::string(v.substr(1, v.size() - 2));
    return std::string(v);
  }

  std::vector<double> numbers(std::string_view v, SourceLocation at) const {
    v = trim(v);
    if (v.size() < 2 || v.front() != '[' || v.back() != ']') fail(at, "expected [numbers], found '" + std::string(v) + "'");
    std::vector<double> out;
    std::istringstream in{std::string(v.substr(1, v.size() - 2))};
    for (std::string w; in >> w;) {
      double d = 0;
      const char* b = w.data();
      const auto [e, ec] = std::from_chars(b, b + w.size(), d);
      if (ec != std::errc() || e != b + w.size()) fail(at, "expected a number, found '" + w + "'");
      out.push_back(d);
    }
    return out;
  }

  void open_section(const std::string& s, SourceLocation at) {
    if (s == "System" || s == "Rules") return;
    int n = 0;
    if (s.rfind("Input", 0) == 0 && std::from_chars(s.data() + 5, s.data() + s.size(), n).ec == std::errc() && n >= 1) {
      if (n != static_cast<int>(kb_.inputs.size()) + 1) fail(at, "expected [Input" + std::to_string(kb_.inputs.size() + 1) + "]");
      kb_.inputs.emplace_back();
      kb_.inputs.back().location = at;
      return;
    }
    if (s.rfind("Output", 0) == 0 && std::from_chars(s.data() + 6, s.data() + s.size(), n).ec == std::errc() && n >= 1) {
      if (n != static_cast<int>(kb_.outputs.size()) + 1) fail(at, "expected [Output" + std::to_string(kb_.outputs.size() + 1) + "]");
      kb_.outputs.emplace_back();
      kb_.outputs.back().location = at;
      return;
    }
    fail(at, "unknown section [" + s + "]; expected [System], [InputN], [OutputN] or [Rules]");
  }

  void entry(const std::string& section, const std::string& key, std::string_view value, SourceLocation at) {
    if (section == "System") {
      if (key == "Name") kb_.name = quoted(value);
      else if (key == "Type") type_ = quoted(value);
      else if (key == "AndMethod" || key == "ImpMethod") {
        const auto t = fis_tnorm(quoted(value));
        if (!t) fail(at, "unknown " + key + " '" + quoted(value) + "'; expected min, prod or a t-norm");
        (key == "AndMethod" ? block_.conjunction : block_.implication) = *t;
      } else if (key == "OrMethod" || key == "AggMethod") {
        const auto s = fis_snorm(quoted(value));
        if (!s) fail(at, "unknown " + key + " '" + quoted(value) + "'; expected max, probor, sum or an s-norm");
        if (key == "OrMethod") block_.disjunction = *s;
        else aggregation_ = *s;
      } else if (key == "DefuzzMethod") {
        const auto d = fis_defuzzifier(quoted(value));
        if (!d) fail(at, "unknown DefuzzMethod '" + quoted(value) + "'; expected centroid, bisector, mom, som or lom");
        method_ = *d;
      }
      // Version, NumInputs, NumOutputs, NumRules: implied by what follows.
      return;
    }
    const bool input = section.rfind("Input", 0) == 0;
    std::string& name = input ? kb_.inputs.back().name : kb_.outputs.back().name;
    double& lo = input ? kb_.inputs.back().minimum : kb_.outputs.back().minimum;
    double& hi = input ? kb_.inputs.back().maximum : kb_.outputs.back().maximum;
    std::vector<Term>& terms = input ? kb_.inputs.back().terms : kb_.outputs.back().terms;
    if (key == "Name") {
      name = quoted(value);
    } else if (key == "Range") {
      const std::vector<double> r = numbers(value, at);
      if (r.size() != 2) fail(at, "expected Range=[minimum maximum]");
      lo = r[0];
      hi = r[1];
    } else if (key == "NumMFs") {
      // implied by the MF lines
    } else if (key.rfind("MF", 0) == 0) {
      // MFn='name':'type',[params]
      const std::size_t colon = value.find(':');
      const std::size_t comma = value.find(',', colon == std::string_view::npos ? 0 : colon);
      if (colon == std::string_view::npos || comma == std::string_view::npos) {
        fail(at, "expected MFn='name':'type',[parameters]");
      }
      Term t;
      t.name = quoted(value.substr(0, colon));
      t.location = at;
      const std::string type = quoted(value.substr(colon + 1, comma - colon - 1));
      const std::vector<double> p = numbers(value.substr(comma + 1), at);
      const auto it = std::find_if(mf_types().begin(), mf_types().end(),
                                   [&](const MfType& m) { return type == m.matlab; });
      if (it == mf_types().end()) {
        fail(at, "unknown membership function '" + type + "'; expected trimf, trapmf, gaussmf, gauss2mf, gbellmf, "
                                                          "sigmf, dsigmf, psigmf, pimf, smf or zmf");
      }
      if (p.size() != it->order.size()) {
        fail(at, type + " takes " + std::to_string(it->order.size()) + " parameters, found " + std::to_string(p.size()));
      }
      t.shape = it->shape;
      for (int k : it->order) t.parameters.push_back(p[static_cast<std::size_t>(k)]);
      terms.push_back(std::move(t));
    } else {
      fail(at, "unknown key '" + key + "'; expected Name, Range, NumMFs or MFn");
    }
  }

  // "i1 i2 ..., o1 ... (w) : c"
  void rule(std::string_view text, SourceLocation at) {
    const std::size_t comma = text.find(',');
    const std::size_t open = text.find('(');
    const std::size_t close = text.find(')');
    const std::size_t colon = text.find(':');
    if (comma == std::string_view::npos || open == std::string_view::npos || close == std::string_view::npos ||
        colon == std::string_view::npos || !(comma < open && open < close && close < colon)) {
      fail(at, "expected a rule \"inputs, outputs (weight) : connection\"");
    }
    const auto ints = [&](std::string_view v, std::size_t count, const std::string& what) {
      std::istringstream in{std::string(v)};
      std::vector<int> out;
      for (std::string w; in >> w;) {
        // Whole numbers, also as fuzzylite writes them ("1.000"); a fraction is fuzzylite's
        // encoding of hedges, which MATLAB does not have.
        double k = 0;
        const auto [e, ec] = std::from_chars(w.data(), w.data() + w.size(), k);
        if (ec != std::errc() || e != w.data() + w.size() || k != std::floor(k) || std::abs(k) > 1e6) {
          fail(at, "expected whole numbers for the " + what + " (membership function indices), found '" + w + "'");
        }
        out.push_back(static_cast<int>(k));
      }
      if (out.size() != count) {
        fail(at, "expected " + std::to_string(count) + " " + what + " indices, found " + std::to_string(out.size()));
      }
      return out;
    };
    const std::vector<int> in = ints(text.substr(0, comma), kb_.inputs.size(), "input");
    const std::vector<int> out = ints(text.substr(comma + 1, open - comma - 1), kb_.outputs.size(), "output");
    double weight = 1;
    {
      const std::string w(trim(text.substr(open + 1, close - open - 1)));
      const auto [e, ec] = std::from_chars(w.data(), w.data() + w.size(), weight);
      if (ec != std::errc() || e != w.data() + w.size()) fail(at, "expected a weight in (w)");
    }
    const std::string c(trim(text.substr(colon + 1)));
    if (c != "1" && c != "2") fail(at, "expected the connection 1 (AND) or 2 (OR), found '" + c + "'");
    Rule r;
    r.number = static_cast<int>(block_.rules.size()) + 1;
    r.location = at;
    r.weight = weight;
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (in[i] == 0) continue;
      const std::size_t t = static_cast<std::size_t>(std::abs(in[i])) - 1;
      if (t >= kb_.inputs[i].terms.size()) fail(at, "input " + std::to_string(i + 1) + " has no membership function " + std::to_string(t + 1));
      Condition cond;
      cond.kind = Condition::Kind::kIs;
      cond.variable = kb_.inputs[i].name;
      cond.term = kb_.inputs[i].terms[t].name;
      if (in[i] < 0) cond.hedges.push_back(Hedge::kNot);
      cond.location = at;
      r.conditions.push_back(cond);
      const int leaf = static_cast<int>(r.conditions.size()) - 1;
      if (r.root < 0) {
        r.root = leaf;
      } else {
        Condition join;
        join.kind = c == "1" ? Condition::Kind::kAnd : Condition::Kind::kOr;
        join.left = r.root;
        join.right = leaf;
        join.location = at;
        r.conditions.push_back(join);
        r.root = static_cast<int>(r.conditions.size()) - 1;
      }
    }
    if (r.root < 0) fail(at, "a rule with no condition (every input index 0)");
    for (std::size_t o = 0; o < out.size(); ++o) {
      if (out[o] == 0) continue;
      if (out[o] < 0) fail(at, "a negated conclusion (output index " + std::to_string(out[o]) + ") is not supported");
      const std::size_t t = static_cast<std::size_t>(out[o]) - 1;
      if (t >= kb_.outputs[o].terms.size()) fail(at, "output " + std::to_string(o + 1) + " has no membership function " + std::to_string(t + 1));
      r.conclusions.push_back({kb_.outputs[o].name, kb_.outputs[o].terms[t].name, at});
    }
    if (r.conclusions.empty()) fail(at, "a rule with no conclusion (every output index 0)");
    block_.rules.push_back(std::move(r));
  }

  std::string_view text_;
  const std::string& file_;
  KnowledgeBase kb_;
  RuleBlock block_;
  std::string type_ = "mamdani";
  Defuzzifier method_ = Defuzzifier::kCentroid;
  SNorm aggregation_ = SNorm::kMaximum;
};

[[noreturn]] void cannot(const KnowledgeBase& kb, SourceLocation at, const std::string& what) {
  throw InputError(kb.source_file, at, "FIS cannot say " + what);
}

// A flat AND or OR of input terms (each with at most a NOT): the leaves, and the connection.
void flat_leaves(const KnowledgeBase& kb, const Rule& r, int node, std::vector<const Condition*>& leaves,
                 Condition::Kind& join) {
  const Condition& c = r.conditions[static_cast<std::size_t>(node)];
  if (c.kind == Condition::Kind::kIs) {
    leaves.push_back(&c);
    return;
  }
  if (c.kind == Condition::Kind::kNot) cannot(kb, r.location, "NOT of a compound condition (rule " + std::to_string(r.number) + ")");
  if (join != Condition::Kind::kIs && join != c.kind) {
    cannot(kb, r.location, "a rule mixing AND and OR (rule " + std::to_string(r.number) + "): its rules are flat");
  }
  join = c.kind;
  flat_leaves(kb, r, c.left, leaves, join);
  flat_leaves(kb, r, c.right, leaves, join);
}

}  // namespace

KnowledgeBase read_fis(std::string_view text, const std::string& file) { return FisReader(text, file).run(); }

std::string write_fis(const KnowledgeBase& kb) {
  kb.validate();
  if (kb.rule_blocks.empty()) cannot(kb, {}, "a knowledge base without rules");
  const RuleBlock& first = kb.rule_blocks.front();
  for (const RuleBlock& b : kb.rule_blocks) {
    if (b.conjunction != first.conjunction || b.disjunction != first.disjunction || b.implication != first.implication) {
      cannot(kb, b.location, "rule blocks with different norms (one AndMethod, OrMethod and ImpMethod for all)");
    }
    if (b.activation.kind != Activation::Kind::kGeneral) cannot(kb, b.location, "an activation method other than General");
  }
  std::optional<Defuzzifier> method;
  std::optional<SNorm> aggregation;
  for (const OutputVariable& o : kb.outputs) {
    const SNorm accu = kb.accumulation_of(o);
    if (fis_name(o.method).empty()) cannot(kb, o.location, "defuzzifier " + std::string(fcl_name(o.method)) + " (Mamdani only)");
    if (method && *method != o.method) cannot(kb, o.location, "outputs with different defuzzifiers (one DefuzzMethod)");
    if (aggregation && *aggregation != accu) {
      cannot(kb, o.location, "outputs with different aggregations (one AggMethod)");
    }
    method = o.method;
    aggregation = accu;
    if (o.lock_previous || !std::isnan(o.default_value)) {
      // FIS has no DEFAULT: an output no rule fires on is left at the middle of its range.
      cannot(kb, o.location, "an output DEFAULT or PREVIOUS lock (output " + o.name + ")");
    }
  }
  std::size_t rule_count = 0;
  for (const RuleBlock& b : kb.rule_blocks) rule_count += b.rules.size();
  std::ostringstream out;
  out.precision(17);
  out << "[System]\nName='" << (kb.name.empty() ? "frameplan" : kb.name) << "'\nType='mamdani'\nVersion=2.0\nNumInputs="
      << kb.inputs.size() << "\nNumOutputs=" << kb.outputs.size() << "\nNumRules=" << rule_count << "\nAndMethod='"
      << fis_name(first.conjunction) << "'\nOrMethod='" << fis_name(first.disjunction) << "'\nImpMethod='"
      << fis_name(first.implication) << "'\nAggMethod='" << fis_name(aggregation.value_or(SNorm::kMaximum))
      << "'\nDefuzzMethod='" << fis_name(method.value_or(Defuzzifier::kCentroid)) << "'\n";
  const auto variable = [&](const char* kind, std::size_t i, const std::string& name, double lo, double hi,
                            const std::vector<Term>& terms) {
    out << "\n[" << kind << i + 1 << "]\nName='" << name << "'\nRange=[" << format_number(lo) << ' ' << format_number(hi)
        << "]\nNumMFs=" << terms.size() << '\n';
    for (std::size_t t = 0; t < terms.size(); ++t) {
      const Term& term = terms[t];
      const auto it = std::find_if(mf_types().begin(), mf_types().end(), [&](const MfType& m) { return m.shape == term.shape; });
      if (it == mf_types().end()) cannot(kb, term.location, "a " + std::string(shape_name(term.shape)) + " term (" + term.name + ")");
      if (term.height != 1.0) cannot(kb, term.location, "a term's height (" + term.name + ")");
      std::vector<double> p(it->order.size());
      for (std::size_t k = 0; k < it->order.size(); ++k) p[static_cast<std::size_t>(it->order[k])] = term.parameters[k];
      out << "MF" << t + 1 << "='" << term.name << "':'" << it->matlab << "',[";
      for (std::size_t k = 0; k < p.size(); ++k) out << (k > 0 ? " " : "") << format_number(p[k]);
      out << "]\n";
    }
  };
  for (std::size_t i = 0; i < kb.inputs.size(); ++i) {
    const InputVariable& v = kb.inputs[i];
    variable("Input", i, v.name, v.minimum, v.maximum, v.terms);
  }
  for (std::size_t i = 0; i < kb.outputs.size(); ++i) {
    const OutputVariable& v = kb.outputs[i];
    variable("Output", i, v.name, v.minimum, v.maximum, v.terms);
  }
  out << "\n[Rules]\n";
  const auto term_index = [](const std::vector<Term>& terms, const std::string& name) {
    for (std::size_t t = 0; t < terms.size(); ++t) {
      if (terms[t].name == name) return static_cast<int>(t) + 1;
    }
    return 0;
  };
  for (const RuleBlock& b : kb.rule_blocks) {
    for (const Rule& r : b.rules) {
      std::vector<const Condition*> leaves;
      Condition::Kind join = Condition::Kind::kIs;
      flat_leaves(kb, r, r.root, leaves, join);
      std::vector<int> in(kb.inputs.size(), 0), outs(kb.outputs.size(), 0);
      for (const Condition* c : leaves) {
        const auto it = std::find_if(kb.inputs.begin(), kb.inputs.end(), [&](const InputVariable& v) { return v.name == c->variable; });
        if (it == kb.inputs.end()) cannot(kb, r.location, "an output in a condition (rule " + std::to_string(r.number) + ": chaining)");
        const std::size_t i = static_cast<std::size_t>(it - kb.inputs.begin());
        if (in[i] != 0) cannot(kb, r.location, "one input twice in a rule (rule " + std::to_string(r.number) + ")");
        if (c->hedges.size() > 1 || (c->hedges.size() == 1 && c->hedges[0] != Hedge::kNot)) {
          cannot(kb, r.location, "hedges other than NOT (rule " + std::to_string(r.number) + ")");
        }
        in[i] = term_index(it->terms, c->term) * (c->hedges.empty() ? 1 : -1);
      }
      for (const Conclusion& c : r.conclusions) {
        const auto it = std::find_if(kb.outputs.begin(), kb.outputs.end(), [&](const OutputVariable& v) { return v.name == c.variable; });
        const std::size_t o = static_cast<std::size_t>(it - kb.outputs.begin());
        if (outs[o] != 0) cannot(kb, r.location, "one output twice in a rule (rule " + std::to_string(r.number) + ")");
        outs[o] = term_index(it->terms, c.term);
      }
      for (std::size_t i = 0; i < in.size(); ++i) out << (i > 0 ? " " : "") << in[i];
      out << ", ";
      for (std::size_t o = 0; o < outs.size(); ++o) out << (o > 0 ? " " : "") << outs[o];
      out << " (" << format_number(r.weight) << ") : " << (join == Condition::Kind::kOr ? 2 : 1) << '\n';
    }
  }
  return out.str();
}

KnowledgeBase read_knowledge_base_file(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".fcl" && ext != ".fll" && ext != ".fis") {
    throw InputError(path, {}, "expected a knowledge base file ending in .fcl, .fll or .fis");
  }
  if (ext == ".fcl") return read_fcl_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, {}, "cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return ext == ".fll" ? read_fll(text.str(), path) : read_fis(text.str(), path);
}

}  // namespace frameplan::fuzzy
