#include "frameplan/fuzzy/engine.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "compiled.h"
#include "dependency_order.h"
#include "frameplan/fuzzy/explanation.h"
#include "frameplan/fuzzy/fcl.h"

namespace frameplan::fuzzy {
namespace {

using internal::ActiveTerm;
using internal::CompiledTerm;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

enum class Op : std::uint8_t { kTerm, kNot, kAnd, kOr };

struct Instruction {  // 12 bytes
  Op op;
  std::uint8_t hedge_count;
  std::uint16_t pad;
  std::uint32_t term;         // kTerm: global term index (into mu_)
  std::uint32_t hedge_begin;  // kTerm: into hedges
};

// How a rule's antecedent is evaluated: the general stack machine, or (the common case)
// a flat AND or OR of hedge-free terms, a tight loop over their memberships.
enum class Form : std::uint8_t { kGeneral, kFlatAnd, kFlatOr };

struct CompiledRule {
  std::uint32_t code_begin;
  std::uint32_t code_end;
  std::uint32_t flat_begin;  // kFlat*: term indices in flat_terms
  std::uint32_t flat_count;
  double weight;
  TNorm conjunction;
  SNorm disjunction;
  Form form;
  bool chained;  // uses an output variable: evaluated once that output is known
  std::uint32_t block;
  std::uint32_t index;  // in the block
  // MIN/MAX norms, no hedges, no NOT, and an AND of terms or ORs of terms: a min of maxes,
  // as term codes in min_max_codes (kGroupStart marks each AND operand's first term).
  bool min_max;
  std::uint32_t min_max_begin;
  std::uint32_t min_max_count;
};

constexpr std::uint32_t kGroupStart = 0x80000000u;

struct RuleAct {  // a rule concluding on an output term
  std::uint32_t rule;
  std::uint32_t term;  // global term index
  TNorm implication;
};

struct CompiledInput {
  double minimum;
  double maximum;
  std::uint32_t term_begin;
  std::uint32_t term_count;
  // Tabulated (every term piecewise linear and continuous on the range): the range cut at
  // every vertex of its terms, anchors b_0 = minimum < ... < b_K = maximum; on interval j
  // (b_j <= x < b_{j+1}, or x = b_K for j = K) term t is y[j][t] + m[j][t] (x - b_j).
  bool tabulated;
  std::uint32_t anchor_begin;  // into in_anchor, K + 1 values
  std::uint32_t anchor_count;
  std::uint32_t table_begin;  // into in_y / in_m, (K + 1) * term_count values
};

struct CompiledOutput {
  double minimum;
  double maximum;
  double default_value;
  std::uint32_t term_begin;
  std::uint32_t term_count;
  std::uint32_t act_begin;
  std::uint32_t act_count;
  std::uint32_t chained_begin;  // activations by chained rules, into chained_acts
  std::uint32_t chained_count;
  std::uint32_t vertex_begin;  // sorted distinct vertices of its terms inside the range
  std::uint32_t vertex_count;
  SNorm aggregation;
  Defuzzifier method;
  bool singleton;
  bool chained;  // used in some antecedent
  bool lock_previous;
  bool lock_range;
  bool exact;  // the exact breakpoint integration applies (shapes, implications, aggregation)
  // COG of MIN-implied, MAX-aggregated piecewise-linear terms (exact mode): degrees per term
  // in Impl::degrees, integrated over the compiled table (internal::table_centroid).
  bool fast;
  std::uint32_t table_begin;  // into centroid_bp and centroid_entry_begin (table_count + 1 each)
  std::uint32_t table_count;
};

}  // namespace

struct Engine::Impl {
  KnowledgeBase kb;
  EngineSettings settings;
  std::vector<std::string> input_names, output_names;
  std::vector<std::vector<std::string>> term_names;  // per output

  std::vector<double> params;
  std::vector<CompiledTerm> terms;
  std::vector<double> poly_x, poly_y, poly_slope;
  std::vector<double> output_vertices;
  std::vector<CompiledInput> inputs;
  std::vector<CompiledOutput> outputs;
  std::vector<std::uint32_t> order;
  std::vector<Instruction> code;
  std::vector<Hedge> hedges;
  std::vector<CompiledRule> rules;
  std::vector<std::uint32_t> flat_terms;
  std::vector<std::uint32_t> min_max_codes;
  std::vector<RuleAct> acts;
  // The rules that are not chained, in order, in the form the evaluation loop reads.
  struct DirectRule {
    std::uint32_t rule;
    std::uint32_t code_begin;  // min_max: into min_max_codes
    std::uint32_t code_count;
    std::uint32_t conclusion_begin;  // into conclusions
    std::uint32_t conclusion_end;
    // The rule's one conclusion when it is into a fast output (degrees[term] = max(degrees[term],
    // strength): branch-free, since strength >= 0 and a max with 0 changes nothing), else kNoTerm.
    std::uint32_t fast_term;
    bool min_max;  // CompiledRule::min_max
    bool all_and;  // min_max with single-term groups only: a plain min
    double weight;
  };
  static constexpr std::uint32_t kNoTerm = 0xffffffffu;
  std::vector<DirectRule> direct_rules;
  std::vector<double> in_anchor, in_y, in_m;
  std::vector<double> centroid_bp;
  std::vector<std::uint32_t> centroid_entry_begin;
  std::vector<internal::CentroidEntry> centroid_entries;

  // Scratch, sized at compile time.
  std::vector<double> mu;
  std::vector<double> strength;
  std::vector<std::uint32_t> stamp;
  std::uint32_t epoch = 0;
  std::vector<double> stack;
  std::vector<ActiveTerm> active;             // per output, at its act_begin
  std::vector<std::uint32_t> active_count;    // per output
  std::vector<std::uint8_t> fired;            // per output: some rule concluding on it fired
  std::vector<double> degrees;                // singleton outputs: per term (global index)
  struct RuleConclusion {
    std::uint32_t output;
    std::uint32_t term;
    TNorm implication;
    bool fast;  // into a fast output: degrees[term] = max(degrees[term], strength)
  };
  std::vector<RuleConclusion> conclusions;    // per rule, at conclusion_begin
  std::vector<std::uint32_t> conclusion_begin;  // per rule, plus one at the end
  std::vector<RuleAct> chained_acts;       // per output, at chained_begin (crisp chaining)
  // Activation chaining with some chained rule: the rules run in order, one pass, each
  // firing one adding its degree to the output terms it concludes (mu of an output term is
  // its activation degree so far); direct_rules and chained_acts are then empty.
  bool ordered = false;
  std::vector<double> antecedent;  // ordered: each rule's antecedent as it was evaluated
  // Ordered: per rule block its activation method and its rules' range in `rules`.
  std::vector<Activation> block_activation;
  std::vector<std::uint32_t> block_begin;  // one per block, plus the end
  std::vector<std::pair<double, std::uint32_t>> heap;  // Highest / Lowest: (degree, rule)
  void trigger(std::uint32_t r, double s);
  internal::Scratch scratch;

  // State.
  std::vector<double> previous;
  std::vector<std::uint8_t> has_previous;
  std::vector<double> set_inputs;
  std::vector<double> last_outputs;

  void build(const KnowledgeBase& source, const EngineSettings& s);
  double run_rule(std::uint32_t r);
  void add_activation(std::uint32_t o, std::uint32_t term, TNorm implication, double s);
  void build_tables();
  void fuzzify(const CompiledInput& ci, double x);
  // Fast outputs: their degrees as an active list, for the general path and explanations.
  std::size_t activate_from_degrees(std::uint32_t o);
  EvalStatus evaluate(const double* in, double* out, Explanation* ex);
  internal::OutputShape shape_of(const CompiledOutput& co, std::size_t count) const {
    return {terms.data(), poly_x.data(), poly_y.data(), poly_slope.data(), active.data() + co.act_begin, count,
            co.aggregation, co.minimum, co.maximum, output_vertices.data() + co.vertex_begin, co.vertex_count};
  }
  void memberships(std::size_t o, double crisp, double* m) const;
  TermChoice choose(std::size_t o, double crisp) const;
};

std::string EngineSettings::validate() const {
  if (resolution < 1) return "resolution must be at least 1";
  if (!(tolerance > 0.0 && tolerance < 1.0)) return "tolerance must lie in (0, 1)";
  return {};
}

namespace {

// A term's vertices clipped to [lo, hi], starting at lo and ending at hi.
void clip_vertices(const Term& term, double lo, double hi, std::vector<double>& xs,
                   std::vector<double>& ys) {
  const std::vector<double> v = term_vertices(term);
  const std::size_t n = v.size() / 2;
  // The value of the vertex line at x, from the right (right = true) or the left.
  const auto value_at = [&](double x, bool right) {
    if (x < v[0] || (x == v[0] && !right)) return v[1];
    if (x > v[2 * (n - 1)] || (x == v[2 * (n - 1)] && right)) return v[2 * n - 1];
    for (std::size_t j = 0; j + 1 < n; ++j) {
      const double x0 = v[2 * j], x1 = v[2 * j + 2];
      const bool inside = right ? (x >= x0 && x < x1) : (x > x0 && x <= x1);
      if (!inside) continue;
      if (!std::isfinite(x0)) return v[2 * j + 3];
      if (!std::isfinite(x1)) return v[2 * j + 1];
      return v[2 * j + 1] + (v[2 * j + 3] - v[2 * j + 1]) * (x - x0) / (x1 - x0);
    }
    return right ? v[2 * n - 1] : v[1];
  };
  xs.push_back(lo);
  ys.push_back(value_at(lo, true));
  for (std::size_t j = 0; j < n; ++j) {
    if (v[2 * j] > lo && v[2 * j] < hi) {
      xs.push_back(v[2 * j]);
      ys.push_back(v[2 * j + 1]);
    }
  }
  xs.push_back(hi);
  ys.push_back(value_at(hi, false));
}

double spike_position(const Term& t) {
  const auto& p = t.parameters;
  switch (t.shape) {
    case TermShape::kTriangle: return (p[0] == p[1] && p[1] == p[2]) ? p[1] : kNan;
    case TermShape::kTrapezoid: return (p[0] == p[3]) ? p[0] : kNan;
    case TermShape::kRectangle: return (p[0] == p[1]) ? p[0] : kNan;
    default: return kNan;
  }
}

}  // namespace

void Engine::Impl::build(const KnowledgeBase& source, const EngineSettings& s) {
  source.validate();
  const std::string problem = s.validate();
  if (!problem.empty()) throw InputError(source.source_file, {}, "engine settings: " + problem);
  kb = source;
  settings = s;
  if (s.chaining) kb.chaining = *s.chaining;
  if (kb.chaining == Chaining::kCrisp) kb.validate();  // the cycle check crisp reading needs

  // Terms: inputs' first, then outputs'.
  std::vector<const Term*> all_terms;
  std::vector<std::pair<double, double>> term_range;
  for (const auto& v : kb.inputs) {
    input_names.push_back(v.name);
    inputs.push_back({v.minimum, v.maximum, static_cast<std::uint32_t>(all_terms.size()),
                      static_cast<std::uint32_t>(v.terms.size()), false, 0, 0, 0});
    for (const Term& t : v.terms) {
      all_terms.push_back(&t);
      term_range.emplace_back(v.minimum, v.maximum);
    }
  }
  for (const auto& v : kb.outputs) {
    output_names.push_back(v.name);
    term_names.emplace_back();
    CompiledOutput co{};
    co.minimum = v.minimum;
    co.maximum = v.maximum;
    co.default_value = v.default_value;
    co.term_begin = static_cast<std::uint32_t>(all_terms.size());
    co.term_count = static_cast<std::uint32_t>(v.terms.size());
    co.method = v.method;
    co.singleton = v.terms.front().shape == TermShape::kSingleton;
    co.lock_previous = v.lock_previous;
    co.lock_range = v.lock_range;
    co.aggregation = SNorm::kMaximum;
    outputs.push_back(co);
    for (const Term& t : v.terms) {
      all_terms.push_back(&t);
      term_names.back().push_back(t.name);
      term_range.emplace_back(v.minimum, v.maximum);
    }
  }
  for (const Term* t : all_terms) params.insert(params.end(), t->parameters.begin(), t->parameters.end());
  std::size_t offset = 0;
  for (std::size_t i = 0; i < all_terms.size(); ++i) {
    const Term& t = *all_terms[i];
    CompiledTerm ct{};
    ct.params = params.data() + offset;
    ct.param_count = static_cast<std::uint32_t>(t.parameters.size());
    offset += t.parameters.size();
    ct.shape = t.shape;
    ct.height = t.height;
    ct.poly_begin = static_cast<std::uint32_t>(poly_x.size());
    if (is_piecewise_linear(t.shape)) clip_vertices(t, term_range[i].first, term_range[i].second, poly_x, poly_y);
    ct.poly_count = static_cast<std::uint32_t>(poly_x.size()) - ct.poly_begin;
    ct.spike_at = spike_position(t);
    ct.support_lo = -INFINITY;
    ct.support_hi = INFINITY;
    if (ct.poly_count > 0) {
      const double* px = poly_x.data() + ct.poly_begin;
      const double* py = poly_y.data() + ct.poly_begin;
      std::uint32_t first = 0, last = ct.poly_count - 1;
      while (first + 1 < ct.poly_count && py[first] == 0.0 && py[first + 1] == 0.0) ++first;
      while (last > 0 && py[last] == 0.0 && py[last - 1] == 0.0) --last;
      if (py[first] == 0.0 || first > 0) ct.support_lo = px[first];
      if (py[last] == 0.0 || last + 1 < ct.poly_count) ct.support_hi = px[last];
    }
    terms.push_back(ct);
  }

  const auto global_term = [&](const std::string& variable, const std::string& term) -> std::uint32_t {
    for (std::size_t i = 0; i < kb.inputs.size(); ++i) {
      if (kb.inputs[i].name != variable) continue;
      for (std::size_t j = 0; j < kb.inputs[i].terms.size(); ++j) {
        if (kb.inputs[i].terms[j].name == term) return inputs[i].term_begin + static_cast<std::uint32_t>(j);
      }
    }
    for (std::size_t i = 0; i < kb.outputs.size(); ++i) {
      if (kb.outputs[i].name != variable) continue;
      for (std::size_t j = 0; j < kb.outputs[i].terms.size(); ++j) {
        if (kb.outputs[i].terms[j].name == term) return outputs[i].term_begin + static_cast<std::uint32_t>(j);
      }
    }
    return 0;  // validate() has ruled this out
  };

  // Rules to postfix code.
  std::size_t max_depth = 1;
  std::vector<std::vector<RuleAct>> per_output(outputs.size());
  for (std::size_t b = 0; b < kb.rule_blocks.size(); ++b) {
    const RuleBlock& block = kb.rule_blocks[b];
    for (std::size_t r = 0; r < block.rules.size(); ++r) {
      const Rule& rule = block.rules[r];
      CompiledRule cr{};
      cr.code_begin = static_cast<std::uint32_t>(code.size());
      cr.weight = rule.weight;
      cr.conjunction = block.conjunction;
      cr.disjunction = block.disjunction;
      cr.block = static_cast<std::uint32_t>(b);
      cr.index = static_cast<std::uint32_t>(r);
      std::size_t depth = 0;
      const auto emit = [&](auto&& self, int node) -> void {
        const Condition& c = rule.conditions[node];
        switch (c.kind) {
          case Condition::Kind::kIs: {
            Instruction ins{Op::kTerm, static_cast<std::uint8_t>(std::min<std::size_t>(c.hedges.size(), 255)), 0,
                            global_term(c.variable, c.term), static_cast<std::uint32_t>(hedges.size())};
            hedges.insert(hedges.end(), c.hedges.begin(), c.hedges.begin() + ins.hedge_count);
            code.push_back(ins);
            ++depth;
            max_depth = std::max(max_depth, depth);
            for (std::size_t o = 0; o < kb.outputs.size(); ++o) {
              if (kb.outputs[o].name == c.variable) outputs[o].chained = true;
            }
            break;
          }
          case Condition::Kind::kNot:
            self(self, c.left);
            code.push_back({Op::kNot, 0, 0, 0, 0});
            break;
          case Condition::Kind::kAnd:
          case Condition::Kind::kOr:
            self(self, c.left);
            self(self, c.right);
            code.push_back({c.kind == Condition::Kind::kAnd ? Op::kAnd : Op::kOr, 0, 0, 0, 0});
            --depth;
            break;
        }
      };
      emit(emit, rule.root);
      cr.code_end = static_cast<std::uint32_t>(code.size());
      // A flat form when every operator is the same (AND or OR) and no term has hedges.
      cr.form = Form::kGeneral;
      Op binary = Op::kTerm;
      bool flat = true;
      for (std::uint32_t i = cr.code_begin; i < cr.code_end && flat; ++i) {
        const Instruction& ins = code[i];
        if (ins.op == Op::kNot || (ins.op == Op::kTerm && ins.hedge_count > 0)) flat = false;
        if (ins.op == Op::kAnd || ins.op == Op::kOr) {
          if (binary != Op::kTerm && binary != ins.op) flat = false;
          binary = ins.op;
        }
      }
      if (flat) {
        cr.form = binary == Op::kOr ? Form::kFlatOr : Form::kFlatAnd;
        cr.flat_begin = static_cast<std::uint32_t>(flat_terms.size());
        for (std::uint32_t i = cr.code_begin; i < cr.code_end; ++i) {
          if (code[i].op == Op::kTerm) flat_terms.push_back(code[i].term);
        }
        cr.flat_count = static_cast<std::uint32_t>(flat_terms.size()) - cr.flat_begin;
      }
      {
        // The min-of-maxes form: AND nodes at the top, OR nodes below them, IS at the leaves.
        std::vector<std::uint32_t> mm;
        bool ok = block.conjunction == TNorm::kMinimum && block.disjunction == SNorm::kMaximum;
        const auto leaves = [&](auto&& self, int node, bool in_or) -> void {
          const Condition& c = rule.conditions[node];
          if (!ok) return;
          switch (c.kind) {
            case Condition::Kind::kIs:
              if (!c.hedges.empty()) ok = false;
              mm.push_back(global_term(c.variable, c.term) | (in_or ? 0u : kGroupStart));
              break;
            case Condition::Kind::kNot: ok = false; break;
            case Condition::Kind::kAnd:
              if (in_or) {
                ok = false;
                break;
              }
              self(self, c.left, false);
              self(self, c.right, false);
              break;
            case Condition::Kind::kOr: {
              const std::size_t first = mm.size();
              self(self, c.left, true);
              self(self, c.right, true);
              if (ok && !in_or) mm[first] |= kGroupStart;
              break;
            }
          }
        };
        leaves(leaves, rule.root, false);
        cr.min_max = ok && !mm.empty();
        cr.min_max_begin = static_cast<std::uint32_t>(min_max_codes.size());
        cr.min_max_count = cr.min_max ? static_cast<std::uint32_t>(mm.size()) : 0;
        if (cr.min_max) min_max_codes.insert(min_max_codes.end(), mm.begin(), mm.end());
      }
      cr.chained = false;
      for (const Condition& c : rule.conditions) {
        if (c.kind == Condition::Kind::kIs && kb.find_output(c.variable) != nullptr) cr.chained = true;
      }
      const auto rule_index = static_cast<std::uint32_t>(rules.size());
      rules.push_back(cr);
      for (const Conclusion& c : rule.conclusions) {
        for (std::size_t o = 0; o < kb.outputs.size(); ++o) {
          if (kb.outputs[o].name != c.variable) continue;
          per_output[o].push_back({rule_index, global_term(c.variable, c.term), block.implication});
        }
      }
    }
  }
  std::size_t max_acts = 1, max_events = 4, max_terms = 1;
  for (std::size_t o = 0; o < outputs.size(); ++o) {
    CompiledOutput& co = outputs[o];
    co.aggregation = kb.accumulation_of(kb.outputs[o]);
    co.act_begin = static_cast<std::uint32_t>(acts.size());
    co.act_count = static_cast<std::uint32_t>(per_output[o].size());
    acts.insert(acts.end(), per_output[o].begin(), per_output[o].end());
    max_acts = std::max<std::size_t>(max_acts, co.act_count);
    max_terms = std::max<std::size_t>(max_terms, co.term_count);
    // Events: vertices and clip crossings (exact), or characteristic points (adaptive).
    std::size_t events = 4;
    for (const RuleAct& a : per_output[o]) {
      events += 2 * terms[a.term].poly_count + 2 * terms[a.term].param_count + 4;
    }
    for (std::uint32_t t = co.term_begin; t < co.term_begin + co.term_count; ++t) events += terms[t].poly_count;
    max_events = std::max(max_events, events);
  }
  // Activation chaining with a chained rule: every rule in order, one pass (ordered).
  ordered = (kb.chaining == Chaining::kActivation &&
             std::any_of(rules.begin(), rules.end(), [](const CompiledRule& r) { return r.chained; })) ||
            std::any_of(kb.rule_blocks.begin(), kb.rule_blocks.end(),
                        [](const RuleBlock& b) { return b.activation.kind != Activation::Kind::kGeneral; });
  {
    std::uint32_t begin = 0;
    for (const RuleBlock& b : kb.rule_blocks) {
      block_activation.push_back(b.activation);
      block_begin.push_back(begin);
      begin += static_cast<std::uint32_t>(b.rules.size());
    }
    block_begin.push_back(begin);
  }
  if (kb.chaining == Chaining::kCrisp) {
    for (std::uint32_t o : internal::output_order(kb)) order.push_back(o);
  } else {
    for (std::uint32_t o = 0; o < outputs.size(); ++o) order.push_back(o);
  }
  {
    std::vector<std::vector<RuleConclusion>> per_rule(rules.size());
    for (std::uint32_t o = 0; o < outputs.size(); ++o) {
      CompiledOutput& co = outputs[o];
      co.chained_begin = static_cast<std::uint32_t>(chained_acts.size());
      for (std::uint32_t a = co.act_begin; a < co.act_begin + co.act_count; ++a) {
        if (rules[acts[a].rule].chained && !ordered) chained_acts.push_back(acts[a]);
        else per_rule[acts[a].rule].push_back({o, acts[a].term, acts[a].implication, false});
      }
      co.chained_count = static_cast<std::uint32_t>(chained_acts.size()) - co.chained_begin;
    }
    for (const auto& list : per_rule) {
      conclusion_begin.push_back(static_cast<std::uint32_t>(conclusions.size()));
      conclusions.insert(conclusions.end(), list.begin(), list.end());
    }
    conclusion_begin.push_back(static_cast<std::uint32_t>(conclusions.size()));
  }
  poly_slope.assign(poly_x.size(), 0.0);
  for (const CompiledTerm& t : terms) {
    for (std::uint32_t j = t.poly_begin; j + 1 < t.poly_begin + t.poly_count; ++j) {
      if (poly_x[j + 1] > poly_x[j]) poly_slope[j] = (poly_y[j + 1] - poly_y[j]) / (poly_x[j + 1] - poly_x[j]);
    }
  }
  for (CompiledOutput& co : outputs) {
    std::vector<double> v;
    for (std::uint32_t t = co.term_begin; t < co.term_begin + co.term_count; ++t) {
      for (std::uint32_t j = terms[t].poly_begin; j < terms[t].poly_begin + terms[t].poly_count; ++j) {
        if (poly_x[j] > co.minimum && poly_x[j] < co.maximum) v.push_back(poly_x[j]);
      }
    }
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    co.vertex_begin = static_cast<std::uint32_t>(output_vertices.size());
    co.vertex_count = static_cast<std::uint32_t>(v.size());
    output_vertices.insert(output_vertices.end(), v.begin(), v.end());
  }
  for (CompiledOutput& co : outputs) {
    std::vector<ActiveTerm> all;
    for (std::uint32_t a = co.act_begin; a < co.act_begin + co.act_count; ++a)
      all.push_back({acts[a].term, acts[a].implication, 1.0});
    internal::OutputShape shape{terms.data(), poly_x.data(), poly_y.data(), poly_slope.data(), all.data(),
                                all.size(), co.aggregation, co.minimum, co.maximum};
    co.exact = !co.singleton && internal::exact_applies(shape);
  }

  build_tables();
  for (RuleConclusion& c : conclusions) c.fast = outputs[c.output].fast;
  for (std::uint32_t r = 0; r < rules.size() && !ordered; ++r) {
    const CompiledRule& cr = rules[r];
    if (cr.chained) continue;
    const std::uint32_t cb = conclusion_begin[r], ce = conclusion_begin[r + 1];
    const std::uint32_t fast_term = ce == cb + 1 && conclusions[cb].fast ? conclusions[cb].term : kNoTerm;
    bool all_and = cr.min_max;
    for (std::uint32_t i = 0; i < cr.min_max_count; ++i) {
      if ((min_max_codes[cr.min_max_begin + i] & kGroupStart) == 0) all_and = false;
    }
    if (all_and) {  // drop the marks
      for (std::uint32_t i = 0; i < cr.min_max_count; ++i) min_max_codes[cr.min_max_begin + i] &= ~kGroupStart;
    }
    direct_rules.push_back(
        {r, cr.min_max_begin, cr.min_max_count, cb, ce, fast_term, cr.min_max, all_and, cr.weight});
  }

  mu.assign(terms.size(), 0.0);
  strength.assign(rules.size(), 0.0);
  antecedent.assign(rules.size(), 0.0);
  heap.reserve(rules.size());
  stamp.assign(rules.size(), 0);
  stack.assign(max_depth + 1, 0.0);
  active.assign(acts.size() + 1, ActiveTerm{});
  active_count.assign(outputs.size(), 0);
  fired.assign(outputs.size(), 0);
  degrees.assign(terms.size(), 0.0);
  (void)max_terms;
  scratch.events.assign(max_events, 0.0);
  scratch.cursors.assign(max_acts, 0);
  scratch.line_l.assign(max_acts, 0.0);
  scratch.line_r.assign(max_acts, 0.0);
  scratch.line_s.assign(max_acts, 0.0);
  scratch.candidates_x.assign(internal::kAdaptiveGrid + max_events, 0.0);
  scratch.candidates_y.assign(internal::kAdaptiveGrid + max_events, 0.0);
  previous.assign(outputs.size(), kNan);
  has_previous.assign(outputs.size(), 0);
  set_inputs.assign(inputs.size(), kNan);
  last_outputs.assign(outputs.size(), kNan);
}

void Engine::Impl::build_tables() {
  // Inputs.
  for (CompiledInput& ci : inputs) {
    ci.tabulated = true;
    std::vector<double> b;
    for (std::uint32_t t = ci.term_begin; t < ci.term_begin + ci.term_count; ++t) {
      const CompiledTerm& ct = terms[t];
      if (ct.poly_count < 2) {
        ci.tabulated = false;
        break;
      }
      for (std::uint32_t j = ct.poly_begin; j < ct.poly_begin + ct.poly_count; ++j) {
        if (j + 1 < ct.poly_begin + ct.poly_count && poly_x[j] == poly_x[j + 1] && poly_y[j] != poly_y[j + 1])
          ci.tabulated = false;  // a jump: membership() decides its side per shape
        if (poly_x[j] > ci.minimum && poly_x[j] < ci.maximum) b.push_back(poly_x[j]);
      }
    }
    if (!ci.tabulated || !(ci.maximum > ci.minimum)) {
      ci.tabulated = false;
      continue;
    }
    std::sort(b.begin(), b.end());
    b.erase(std::unique(b.begin(), b.end()), b.end());
    b.insert(b.begin(), ci.minimum);
    b.push_back(ci.maximum);
    ci.anchor_begin = static_cast<std::uint32_t>(in_anchor.size());
    ci.anchor_count = static_cast<std::uint32_t>(b.size());
    ci.table_begin = static_cast<std::uint32_t>(in_y.size());
    in_anchor.insert(in_anchor.end(), b.begin(), b.end());
    for (std::size_t j = 0; j < b.size(); ++j) {
      for (std::uint32_t t = ci.term_begin; t < ci.term_begin + ci.term_count; ++t) {
        const CompiledTerm& ct = terms[t];
        const double* px = poly_x.data() + ct.poly_begin;
        const double* py = poly_y.data() + ct.poly_begin;
        const double y = internal::poly_value_right(px, py, ct.poly_count, b[j]);
        double m = 0.0;
        if (j + 1 < b.size())
          m = (internal::poly_value_left(px, py, ct.poly_count, b[j + 1]) - y) / (b[j + 1] - b[j]);
        in_y.push_back(y);
        in_m.push_back(m);
      }
    }
  }
  // Outputs: the centroid table.
  std::size_t widest = 1;
  for (std::uint32_t o = 0; o < outputs.size(); ++o) {
    CompiledOutput& co = outputs[o];
    co.fast = !co.singleton && co.exact && settings.mode == DefuzzificationMode::kExact &&
              co.aggregation == SNorm::kMaximum && co.method == Defuzzifier::kCentroid && co.maximum > co.minimum;
    std::vector<std::uint8_t> concluded(co.term_count, 0);
    for (std::uint32_t a = co.act_begin; a < co.act_begin + co.act_count; ++a) {
      if (acts[a].implication != TNorm::kMinimum) co.fast = false;
      concluded[acts[a].term - co.term_begin] = 1;
    }
    for (std::uint32_t t = 0; t < co.term_count; ++t) {
      if (concluded[t] && terms[co.term_begin + t].poly_count < 2) co.fast = false;
    }
    if (!co.fast) continue;
    std::vector<double> b(output_vertices.begin() + co.vertex_begin,
                          output_vertices.begin() + co.vertex_begin + co.vertex_count);
    b.insert(b.begin(), co.minimum);
    b.push_back(co.maximum);
    co.table_begin = static_cast<std::uint32_t>(centroid_bp.size());
    co.table_count = static_cast<std::uint32_t>(b.size() - 1);
    for (std::size_t j = 0; j < b.size(); ++j) {
      centroid_bp.push_back(b[j]);
      centroid_entry_begin.push_back(static_cast<std::uint32_t>(centroid_entries.size()));
      if (j + 1 == b.size()) break;
      for (std::uint32_t t = 0; t < co.term_count; ++t) {
        if (!concluded[t]) continue;
        const CompiledTerm& ct = terms[co.term_begin + t];
        const double* px = poly_x.data() + ct.poly_begin;
        const double* py = poly_y.data() + ct.poly_begin;
        const double yl = internal::poly_value_right(px, py, ct.poly_count, b[j]);
        const double yr = internal::poly_value_left(px, py, ct.poly_count, b[j + 1]);
        if (yl > 0.0 || yr > 0.0) centroid_entries.push_back({co.term_begin + t, 0, yl, yr});
      }
      widest = std::max<std::size_t>(widest, centroid_entries.size() - centroid_entry_begin.back());
    }
  }
  scratch.tab_l.assign(widest, 0.0);
  scratch.tab_r.assign(widest, 0.0);
  scratch.tab_d.assign(widest, 0.0);
  scratch.tab_gl.assign(widest, 0.0);
  scratch.tab_gr.assign(widest, 0.0);
  scratch.tab_u.assign(widest + 2, 0.0);
  scratch.tab_p.assign(widest * widest + 2, 0.0);
}

[[gnu::always_inline]] inline void Engine::Impl::fuzzify(const CompiledInput& ci, double x) {
  double* m = mu.data() + ci.term_begin;
  if (!ci.tabulated) {
    for (std::uint32_t t = 0; t < ci.term_count; ++t) m[t] = internal::term_membership(terms[ci.term_begin + t], x);
    return;
  }
  const double* b = in_anchor.data() + ci.anchor_begin;
  std::uint32_t j = 0;
  for (std::uint32_t k = 1; k < ci.anchor_count; ++k) j += b[k] <= x ? 1u : 0u;  // branch-free
  const double dx = x - b[j];
  const std::size_t row = ci.table_begin + static_cast<std::size_t>(j) * ci.term_count;
  const double* y = in_y.data() + row;
  const double* s = in_m.data() + row;
  for (std::uint32_t t = 0; t < ci.term_count; ++t) m[t] = y[t] + s[t] * dx;
}

std::size_t Engine::Impl::activate_from_degrees(std::uint32_t o) {
  const CompiledOutput& co = outputs[o];
  ActiveTerm* act = active.data() + co.act_begin;
  std::uint32_t n = 0;
  for (std::uint32_t t = co.term_begin; t < co.term_begin + co.term_count; ++t) {
    if (degrees[t] > 0.0) act[n++] = {t, TNorm::kMinimum, degrees[t]};
  }
  active_count[o] = n;
  return n;
}

void Engine::Impl::add_activation(std::uint32_t o, std::uint32_t term, TNorm implication, double s) {
  const CompiledOutput& co = outputs[o];
  fired[o] = 1;
  if (co.singleton || co.fast) {  // fast: MAX aggregation, one degree per term
    degrees[term] = compute(co.aggregation, degrees[term], s);
    return;
  }
  ActiveTerm* act = active.data() + co.act_begin;
  std::uint32_t& n = active_count[o];
  if (co.aggregation == SNorm::kMaximum) {
    // max over I(mu, d_k) is I(mu, max d_k) for any t-norm (monotone): one entry per term.
    for (std::uint32_t k = 0; k < n; ++k) {
      if (act[k].term == term && act[k].implication == implication) {
        act[k].degree = std::max(act[k].degree, s);
        return;
      }
    }
  }
  act[n++] = {term, implication, s};
}

// Ordered evaluation: rule r fires with degree s into every output term it concludes; an
// output term that antecedents read takes it into its activation degree so far.
void Engine::Impl::trigger(std::uint32_t r, double s) {
  strength[r] = s;
  for (std::uint32_t c = conclusion_begin[r]; c < conclusion_begin[r + 1]; ++c) {
    const RuleConclusion& rc = conclusions[c];
    add_activation(rc.output, rc.term, rc.implication, s);
    if (outputs[rc.output].chained) mu[rc.term] = compute(outputs[rc.output].aggregation, mu[rc.term], s);
  }
}

[[gnu::always_inline]] inline double Engine::Impl::run_rule(std::uint32_t r) {
  const CompiledRule& cr = rules[r];
  if (cr.form != Form::kGeneral) {
    const std::uint32_t* t = flat_terms.data() + cr.flat_begin;
    double v = mu[t[0]];
    if (cr.form == Form::kFlatAnd) {
      if (cr.conjunction == TNorm::kMinimum) {
        for (std::uint32_t i = 1; i < cr.flat_count; ++i) v = std::min(v, mu[t[i]]);
      } else {
        for (std::uint32_t i = 1; i < cr.flat_count; ++i) v = compute(cr.conjunction, v, mu[t[i]]);
      }
    } else if (cr.disjunction == SNorm::kMaximum) {
      for (std::uint32_t i = 1; i < cr.flat_count; ++i) v = std::max(v, mu[t[i]]);
    } else {
      for (std::uint32_t i = 1; i < cr.flat_count; ++i) v = compute(cr.disjunction, v, mu[t[i]]);
    }
    return v;
  }
  double* st = stack.data();
  std::size_t sp = 0;
  for (std::uint32_t i = cr.code_begin; i < cr.code_end; ++i) {
    const Instruction& ins = code[i];
    switch (ins.op) {
      case Op::kTerm: {
        double v = mu[ins.term];
        for (std::uint32_t h = ins.hedge_count; h > 0; --h) v = apply_hedge(hedges[ins.hedge_begin + h - 1], v);
        st[sp++] = v;
        break;
      }
      case Op::kNot:
        st[sp - 1] = 1.0 - st[sp - 1];
        break;
      case Op::kAnd:
        --sp;
        st[sp - 1] = cr.conjunction == TNorm::kMinimum ? std::min(st[sp - 1], st[sp])
                                                       : compute(cr.conjunction, st[sp - 1], st[sp]);
        break;
      case Op::kOr:
        --sp;
        st[sp - 1] = cr.disjunction == SNorm::kMaximum ? std::max(st[sp - 1], st[sp])
                                                       : compute(cr.disjunction, st[sp - 1], st[sp]);
        break;
    }
  }
  return st[0];
}

EvalStatus Engine::Impl::evaluate(const double* in, double* out, Explanation* ex) {
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (std::isnan(in[i])) {
      std::fill(out, out + outputs.size(), kNan);
      return EvalStatus::kNanInput;
    }
  }
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const CompiledInput& ci = inputs[i];
    const double x = std::clamp(in[i], ci.minimum, ci.maximum);
    fuzzify(ci, x);
    if (ex != nullptr) {
      InputExplanation ie;
      ie.variable = input_names[i];
      ie.value = in[i];
      ie.used_value = x;
      ie.clamped = x != in[i];
      for (std::uint32_t t = 0; t < ci.term_count; ++t)
        ie.memberships.push_back({kb.inputs[i].terms[t].name, mu[ci.term_begin + t]});
      ex->inputs.push_back(std::move(ie));
    }
  }
  if (++epoch == 0) {
    std::fill(stamp.begin(), stamp.end(), 0);
    epoch = 1;
  }
  for (std::uint32_t o = 0; o < outputs.size(); ++o) {
    active_count[o] = 0;
    fired[o] = 0;
    if (outputs[o].singleton || outputs[o].fast) {
      double* d = degrees.data() + outputs[o].term_begin;
      std::fill(d, d + outputs[o].term_count, 0.0);
    }
  }
  // Rules on inputs only, in one tight pass, each firing rule straight into its outputs'
  // activations; chained rules wait for the outputs they use. Their strengths are not kept
  // (an explanation runs them again). Fast outputs' `fired` is set after the loop from their
  // degrees (> 0 exactly when a rule concluding on them fired), so the loop stores only doubles.
  {
    const double* m = mu.data();
    const std::uint32_t* mm = min_max_codes.data();
    double* deg = degrees.data();
    for (const DirectRule& dr : direct_rules) {
      double v;
      if (dr.all_and) {
        const std::uint32_t* c = mm + dr.code_begin;
        switch (dr.code_count) {  // the usual sizes unrolled (the branch predicts well)
          case 1: v = m[c[0]]; break;
          case 2: v = std::min(m[c[0]], m[c[1]]); break;
          case 3: v = std::min(std::min(m[c[0]], m[c[1]]), m[c[2]]); break;
          case 4: v = std::min(std::min(m[c[0]], m[c[1]]), std::min(m[c[2]], m[c[3]])); break;
          default:
            v = m[c[0]];
            for (std::uint32_t i = 1; i < dr.code_count; ++i) v = std::min(v, m[c[i]]);
        }
      } else if (dr.min_max) {
        // min over groups of max over their terms, branch-free (memberships lie in [0, 1]).
        const std::uint32_t* c = mm + dr.code_begin;
        double g = INFINITY;
        v = INFINITY;
        for (std::uint32_t i = 0; i < dr.code_count; ++i) {
          const bool start = (c[i] & kGroupStart) != 0;
          const double x = m[c[i] & ~kGroupStart];
          v = start ? std::min(v, g) : v;
          g = start ? x : std::max(g, x);
        }
        v = std::min(v, g);
      } else {
        v = run_rule(dr.rule);
      }
      const double s = dr.weight * v;
      if (dr.fast_term != kNoTerm) {
        deg[dr.fast_term] = std::max(deg[dr.fast_term], s);
        continue;
      }
      for (std::uint32_t c = dr.conclusion_begin; c < dr.conclusion_end; ++c) {
        const RuleConclusion& rc = conclusions[c];
        if (rc.fast) {
          deg[rc.term] = std::max(deg[rc.term], s);
        } else if (s > 0.0) {
          add_activation(rc.output, rc.term, rc.implication, s);
        }
      }
    }
  }
  if (ordered) {
    // fuzzylite's order: an output term read by a rule holds the aggregate of the degrees
    // the rules before it added to it.
    for (const CompiledOutput& co : outputs) {
      if (co.chained) std::fill(mu.begin() + co.term_begin, mu.begin() + co.term_begin + co.term_count, 0.0);
    }
    // fuzzylite compares degrees to 1e-6 (its macheps): a rule fires above it.
    constexpr double kEps = 1e-6;
    const auto activate = [&](std::uint32_t r) {
      const double a = run_rule(r);
      antecedent[r] = a;
      strength[r] = 0.0;
      stamp[r] = epoch;
      return rules[r].weight * a;
    };
    for (std::size_t b = 0; b < block_activation.size(); ++b) {
      const Activation& act = block_activation[b];
      const std::uint32_t rb = block_begin[b], re = block_begin[b + 1];
      switch (act.kind) {
        case Activation::Kind::kGeneral:
          for (std::uint32_t r = rb; r < re; ++r) {
            const double s = activate(r);
            if (s > 0.0) trigger(r, s);
          }
          break;
        case Activation::Kind::kFirst:
        case Activation::Kind::kLast: {
          int fired_rules = 0;
          const bool first = act.kind == Activation::Kind::kFirst;
          for (std::uint32_t k = 0; k < re - rb; ++k) {
            const std::uint32_t r = first ? rb + k : re - 1 - k;
            const double s = activate(r);
            if (fired_rules < act.count && s > kEps && s > act.threshold - kEps) {
              trigger(r, s);
              ++fired_rules;
            }
          }
          break;
        }
        case Activation::Kind::kHighest:
        case Activation::Kind::kLowest: {
          // Every rule first, then the `count` best, as a binary heap of the rules in order
          // (fuzzylite's priority queue: the same comparisons, so the same order on ties).
          const bool highest = act.kind == Activation::Kind::kHighest;
          const auto less = [highest](const std::pair<double, std::uint32_t>& x,
                                      const std::pair<double, std::uint32_t>& y) {
            return highest ? x.first < y.first : x.first > y.first;
          };
          heap.clear();
          for (std::uint32_t r = rb; r < re; ++r) {
            const double s = activate(r);
            if (s > kEps) {
              heap.emplace_back(s, r);
              std::push_heap(heap.begin(), heap.end(), less);
            }
          }
          for (int n = 0; n < act.count && !heap.empty(); ++n) {
            std::pop_heap(heap.begin(), heap.end(), less);
            trigger(heap.back().second, heap.back().first);
            heap.pop_back();
          }
          break;
        }
        case Activation::Kind::kProportional: {
          double sum = 0.0;
          for (std::uint32_t r = rb; r < re; ++r) {
            strength[r] = activate(r);
            sum += strength[r];
          }
          for (std::uint32_t r = rb; r < re; ++r) {
            const double s = strength[r] / sum;
            strength[r] = 0.0;
            if (s > kEps) trigger(r, s);
          }
          break;
        }
        case Activation::Kind::kThreshold:
          for (std::uint32_t r = rb; r < re; ++r) {
            const double s = activate(r);
            const bool equal = std::abs(s - act.threshold) < kEps;
            bool pass = false;
            switch (act.comparison) {
              case Activation::Comparison::kLess: pass = !equal && s < act.threshold; break;
              case Activation::Comparison::kLessOrEqual: pass = equal || s < act.threshold; break;
              case Activation::Comparison::kEqual: pass = equal; break;
              case Activation::Comparison::kNotEqual: pass = !equal; break;
              case Activation::Comparison::kGreaterOrEqual: pass = equal || s > act.threshold; break;
              case Activation::Comparison::kGreater: pass = !equal && s > act.threshold; break;
            }
            if (pass && s > kEps) trigger(r, s);
          }
          break;
      }
    }
  }
  for (std::uint32_t o = 0; o < outputs.size(); ++o) {
    const CompiledOutput& co = outputs[o];
    if (!co.fast) continue;
    for (std::uint32_t t = co.term_begin; t < co.term_begin + co.term_count; ++t) {
      if (degrees[t] > 0.0) fired[o] = 1;
    }
  }
  for (std::uint32_t o : order) {
    const CompiledOutput& co = outputs[o];
    for (std::uint32_t a = co.chained_begin; a < co.chained_begin + co.chained_count; ++a) {
      const RuleAct& act = chained_acts[a];
      if (stamp[act.rule] != epoch) {
        stamp[act.rule] = epoch;
        strength[act.rule] = rules[act.rule].weight * run_rule(act.rule);
      }
      const double s = strength[act.rule];
      if (s > 0.0) add_activation(o, act.term, act.implication, s);
    }
    const bool any_fired = fired[o] != 0;
    if (co.fast && ex != nullptr) activate_from_degrees(o);
    double value = kNan;
    bool used_previous = false;
    if (any_fired && co.fast) {
      const internal::CentroidTable table{centroid_bp.data() + co.table_begin,
                                          centroid_entry_begin.data() + co.table_begin, centroid_entries.data(),
                                          co.table_count};
      value = internal::table_centroid(table, degrees.data(), scratch);
      if (std::isnan(value)) {  // zero area: spikes only (the general path knows them)
        value = internal::defuzzify_shape(shape_of(co, activate_from_degrees(o)), co.method,
                                          internal::Method::kExact, co.exact, settings.resolution,
                                          settings.tolerance, scratch);
      }
    } else if (any_fired) {
      if (co.singleton) {
        value = internal::defuzzify_singletons(terms.data() + co.term_begin, degrees.data() + co.term_begin,
                                               co.term_count, co.method);
      } else {
        const internal::Method how = settings.mode == DefuzzificationMode::kSampled ? internal::Method::kSampled
                                                                                  : internal::Method::kExact;
        value = internal::defuzzify_shape(shape_of(co, active_count[o]), co.method, how, co.exact, settings.resolution,
                                          settings.tolerance, scratch);
      }
    }
    const bool defaulted = std::isnan(value);
    if (defaulted) {
      if (co.lock_previous && has_previous[o]) {
        value = previous[o];
        used_previous = true;
      } else {
        value = co.default_value;
      }
    }
    if (co.lock_range && !std::isnan(value)) value = std::clamp(value, co.minimum, co.maximum);
    out[o] = value;
    if (!std::isnan(value)) {
      previous[o] = value;
      has_previous[o] = 1;
    }
    if (co.chained && !ordered) {  // crisp chaining: the rules reading it see its value
      for (std::uint32_t t = co.term_begin; t < co.term_begin + co.term_count; ++t)
        mu[t] = std::isnan(value) ? 0.0 : internal::term_membership(terms[t], value);
    }
    if (ex != nullptr) {
      OutputExplanation oe;
      oe.variable = output_names[o];
      oe.value = value;
      oe.no_rule_fired = !any_fired;
      oe.used_default = defaulted && !used_previous;
      oe.used_previous = used_previous;
      oe.method = std::string(fcl_name(co.method));
      const std::size_t na = active_count[o];
      const internal::OutputShape shape = shape_of(co, na);
      oe.exact = co.exact && settings.mode == DefuzzificationMode::kExact;
      for (std::uint32_t t = 0; t < co.term_count; ++t) {
        double d = 0.0;
        if (co.singleton) {
          d = degrees[co.term_begin + t];
        } else {
          for (std::size_t k = 0; k < na; ++k) {
            const ActiveTerm& at = active[co.act_begin + k];
            if (at.term == co.term_begin + t) d = compute(co.aggregation, d, at.degree);
          }
        }
        oe.activations.push_back({term_names[o][t], d});
      }
      if (co.singleton) {
        for (std::uint32_t t = 0; t < co.term_count; ++t)
          oe.shape.emplace_back(terms[co.term_begin + t].params[0], degrees[co.term_begin + t]);
      } else if (any_fired) {
        oe.shape = internal::trace_shape(shape, 201, scratch);
      }
      const TermChoice choice = choose(o, value);
      if (choice.best >= 0) {
        oe.chosen = term_names[o][choice.best];
        oe.chosen_membership = choice.best_membership;
      }
      if (choice.runner_up >= 0) {
        oe.runner_up = term_names[o][choice.runner_up];
        oe.runner_up_membership = choice.runner_up_membership;
      }
      oe.margin = choice.margin;
      ex->outputs.push_back(std::move(oe));
    }
  }
  if (ex != nullptr) {
    for (std::uint32_t r = 0; r < rules.size(); ++r) {
      const CompiledRule& cr = rules[r];
      if (stamp[r] != epoch) {  // a rule concluding on nothing evaluated: run it for the record
        stamp[r] = epoch;
        strength[r] = cr.weight * run_rule(r);
      }
      RuleExplanation re;
      const RuleBlock& block = kb.rule_blocks[cr.block];
      const Rule& rule = block.rules[cr.index];
      re.block = block.name;
      re.number = rule.number;
      re.text = format_rule(rule);
      re.weight = cr.weight;
      re.antecedent = ordered ? antecedent[r] : run_rule(r);
      re.strength = strength[r];
      ex->rules.push_back(std::move(re));
    }
    // Outputs in declaration order, not evaluation order.
    std::sort(ex->outputs.begin(), ex->outputs.end(), [&](const OutputExplanation& a, const OutputExplanation& b) {
      return std::find(output_names.begin(), output_names.end(), a.variable) <
             std::find(output_names.begin(), output_names.end(), b.variable);
    });
  }
  return EvalStatus::kOk;
}

void Engine::Impl::memberships(std::size_t o, double crisp, double* m) const {
  const CompiledOutput& co = outputs[o];
  for (std::uint32_t t = 0; t < co.term_count; ++t) {
    const CompiledTerm& ct = terms[co.term_begin + t];
    if (std::isnan(crisp)) {
      m[t] = 0.0;
    } else if (co.singleton) {
      m[t] = std::max(0.0, 1.0 - std::abs(crisp - ct.params[0]) / (co.maximum - co.minimum));
    } else {
      m[t] = internal::term_membership(ct, crisp);
    }
  }
}

TermChoice Engine::Impl::choose(std::size_t o, double crisp) const {
  TermChoice c;
  if (std::isnan(crisp)) return c;
  const CompiledOutput& co = outputs[o];
  double best = -1.0, second = -1.0;
  for (std::uint32_t t = 0; t < co.term_count; ++t) {
    const CompiledTerm& ct = terms[co.term_begin + t];
    const double m = co.singleton ? std::max(0.0, 1.0 - std::abs(crisp - ct.params[0]) / (co.maximum - co.minimum))
                                  : internal::term_membership(ct, crisp);
    if (m > best) {
      second = best;
      c.runner_up = c.best;
      best = m;
      c.best = static_cast<int>(t);
    } else if (m > second) {
      second = m;
      c.runner_up = static_cast<int>(t);
    }
  }
  c.best_membership = best;
  c.runner_up_membership = c.runner_up >= 0 ? second : 0.0;
  c.margin = best - c.runner_up_membership;
  return c;
}

// ---- Engine ----------------------------------------------------------------------------

Engine::Engine(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Engine Engine::compile(const KnowledgeBase& kb, const EngineSettings& settings) {
  auto impl = std::make_unique<Impl>();
  impl->build(kb, settings);
  return Engine(std::move(impl));
}

Engine::Engine(const Engine& other) : impl_(std::make_unique<Impl>()) {
  impl_->build(other.impl_->kb, other.impl_->settings);
  impl_->previous = other.impl_->previous;
  impl_->has_previous = other.impl_->has_previous;
  impl_->set_inputs = other.impl_->set_inputs;
  impl_->last_outputs = other.impl_->last_outputs;
}

Engine& Engine::operator=(const Engine& other) {
  if (this != &other) *this = Engine(other);
  return *this;
}

Engine::Engine(Engine&&) noexcept = default;
Engine& Engine::operator=(Engine&&) noexcept = default;
Engine::~Engine() = default;

std::size_t Engine::input_count() const { return impl_->inputs.size(); }
std::size_t Engine::output_count() const { return impl_->outputs.size(); }
const std::string& Engine::input_name(std::size_t i) const { return impl_->input_names.at(i); }
const std::string& Engine::output_name(std::size_t i) const { return impl_->output_names.at(i); }

int Engine::input_index(std::string_view name) const {
  for (std::size_t i = 0; i < impl_->input_names.size(); ++i) {
    if (impl_->input_names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

int Engine::output_index(std::string_view name) const {
  for (std::size_t i = 0; i < impl_->output_names.size(); ++i) {
    if (impl_->output_names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

std::size_t Engine::term_count(std::size_t output) const { return impl_->term_names.at(output).size(); }
const std::string& Engine::term_name(std::size_t output, std::size_t term) const {
  return impl_->term_names.at(output).at(term);
}
const KnowledgeBase& Engine::knowledge_base() const { return impl_->kb; }
const EngineSettings& Engine::settings() const { return impl_->settings; }

EvalStatus Engine::evaluate(const double* inputs, double* outputs) {
  return impl_->evaluate(inputs, outputs, nullptr);
}

std::size_t Engine::evaluate_batch(const double* inputs, std::size_t count, double* outputs) {
  const std::size_t ni = impl_->inputs.size(), no = impl_->outputs.size();
  std::size_t rejected = 0;
  for (std::size_t i = 0; i < count; ++i) {
    if (impl_->evaluate(inputs + i * ni, outputs + i * no, nullptr) != EvalStatus::kOk) ++rejected;
  }
  return rejected;
}

void Engine::set_input(std::string_view name, double value) {
  const int i = input_index(name);
  if (i < 0) throw InputError(impl_->kb.source_file, {}, "no input variable '" + std::string(name) + "'");
  impl_->set_inputs[i] = value;
}

void Engine::process() {
  for (std::size_t i = 0; i < impl_->set_inputs.size(); ++i) {
    if (std::isnan(impl_->set_inputs[i]))
      throw InputError(impl_->kb.source_file, {}, "input '" + impl_->input_names[i] + "' is nan (or was not set)");
  }
  impl_->evaluate(impl_->set_inputs.data(), impl_->last_outputs.data(), nullptr);
}

double Engine::output(std::string_view name) const {
  const int o = output_index(name);
  if (o < 0) throw InputError(impl_->kb.source_file, {}, "no output variable '" + std::string(name) + "'");
  return impl_->last_outputs[o];
}

double Engine::output(std::size_t i) const { return impl_->last_outputs.at(i); }

std::string_view Engine::chosen_term(std::string_view name) const {
  const int o = output_index(name);
  if (o < 0) throw InputError(impl_->kb.source_file, {}, "no output variable '" + std::string(name) + "'");
  const TermChoice c = impl_->choose(o, impl_->last_outputs[o]);
  if (c.best < 0) return {};
  return impl_->term_names[o][c.best];
}

TermChoice Engine::choose_term(std::size_t output, double crisp) const { return impl_->choose(output, crisp); }

void Engine::term_memberships(std::size_t output, double crisp, double* memberships) const {
  impl_->memberships(output, crisp, memberships);
}

void Engine::reset() {
  std::fill(impl_->previous.begin(), impl_->previous.end(), kNan);
  std::fill(impl_->has_previous.begin(), impl_->has_previous.end(), 0);
}

Explanation Engine::explain(const double* inputs) const {
  for (std::size_t i = 0; i < impl_->inputs.size(); ++i) {
    if (std::isnan(inputs[i]))
      throw InputError(impl_->kb.source_file, {}, "input '" + impl_->input_names[i] + "' is nan");
  }
  Engine copy(*this);
  Explanation ex;
  std::vector<double> out(impl_->outputs.size());
  copy.impl_->evaluate(inputs, out.data(), &ex);
  return ex;
}

}  // namespace frameplan::fuzzy
