// The engine's compiler: a validated KnowledgeBase turned into Engine::Impl's flat arrays
// (terms and their clipped vertices, rules as postfix code with their flat and min-of-maxes
// forms, outputs' activation lists, the input and centroid tables), and every scratch
// buffer the evaluation uses sized here, so that evaluating allocates nothing.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "compiled.h"
#include "dependency_order.h"
#include "engine_impl.h"
#include "frameplan/fuzzy/errors.h"

namespace frameplan::fuzzy {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();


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

  compile_terms();
  std::size_t max_depth = 1;
  std::vector<std::vector<RuleAct>> per_output(outputs.size());
  compile_rules(max_depth, per_output);
  std::size_t max_acts = 1, max_events = 4;
  compile_outputs(per_output, max_acts, max_events);
  compile_order();
  compile_conclusions();
  compile_output_shapes();
  build_input_tables();
  build_centroid_tables();
  for (RuleConclusion& c : conclusions) c.fast = outputs[c.output].fast;
  compile_direct_rules();
  size_buffers(max_depth, max_acts, max_events);
}

// Terms: inputs' first, then outputs'; each with its parameters, its vertices clipped to its
// variable's range (piecewise-linear shapes) and where it is zero.
void Engine::Impl::compile_terms() {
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
}

// A term's global index (into mu and terms) by its variable's and its own name.
std::uint32_t Engine::Impl::global_term(const std::string& variable, const std::string& term) const {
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
}

// Rules to postfix code, with the flat and min-of-maxes forms where they apply; each
// conclusion on an output listed for that output (per_output).
void Engine::Impl::compile_rules(std::size_t& max_depth, std::vector<std::vector<RuleAct>>& per_output) {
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
      emit_code(rule, max_depth);
      cr.code_end = static_cast<std::uint32_t>(code.size());
      compile_flat_form(cr);
      compile_min_max_form(block, rule, cr);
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
}

// A rule's antecedent as postfix code (appended to code and hedges); max_depth grows to the
// deepest stack it needs. Outputs read by a condition are marked chained.
void Engine::Impl::emit_code(const Rule& rule, std::size_t& max_depth) {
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
}

// A flat form when every operator is the same (AND or OR) and no term has hedges.
void Engine::Impl::compile_flat_form(CompiledRule& cr) {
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
}

// The min-of-maxes form: AND nodes at the top, OR nodes below them, IS at the leaves.
void Engine::Impl::compile_min_max_form(const RuleBlock& block, const Rule& rule, CompiledRule& cr) {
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

// Each output's activations (from per_output) and aggregation; the most activations of an
// output and the most events a defuzzification of one can see, for the scratch buffers.
void Engine::Impl::compile_outputs(const std::vector<std::vector<RuleAct>>& per_output, std::size_t& max_acts,
                                   std::size_t& max_events) {
  for (std::size_t o = 0; o < outputs.size(); ++o) {
    CompiledOutput& co = outputs[o];
    co.aggregation = kb.accumulation_of(kb.outputs[o]);
    co.act_begin = static_cast<std::uint32_t>(acts.size());
    co.act_count = static_cast<std::uint32_t>(per_output[o].size());
    acts.insert(acts.end(), per_output[o].begin(), per_output[o].end());
    max_acts = std::max<std::size_t>(max_acts, co.act_count);
    // Events: vertices and clip crossings (exact), or characteristic points (adaptive).
    std::size_t events = 4;
    for (const RuleAct& a : per_output[o]) {
      events += 2 * terms[a.term].poly_count + 2 * terms[a.term].param_count + 4;
    }
    for (std::uint32_t t = co.term_begin; t < co.term_begin + co.term_count; ++t) events += terms[t].poly_count;
    max_events = std::max(max_events, events);
  }
}

// Whether the rules run ordered (one pass in order, per block by its activation method),
// the blocks' rule ranges, and the order in which the outputs are defuzzified.
void Engine::Impl::compile_order() {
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
}

// Per rule, its conclusions (activations of chained rules under crisp chaining wait, per
// output, in chained_acts).
void Engine::Impl::compile_conclusions() {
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

// The vertex lines' slopes, each output's sorted distinct vertices inside its range, and
// whether the exact breakpoint integration applies to it.
void Engine::Impl::compile_output_shapes() {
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
}

// Inputs whose terms are all piecewise linear and continuous: tabulated (anchors, and per
// interval each term's value and slope), so fuzzifying is a search and a line per term.
void Engine::Impl::build_input_tables() {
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
}

// Fast outputs (COG of MIN-implied, MAX-aggregated piecewise-linear terms, exact mode): the
// centroid table, and the table_centroid scratch sized for its widest interval.
void Engine::Impl::build_centroid_tables() {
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

// The rules that are not chained, in the form the evaluation's tight loop reads (none when
// ordered).
void Engine::Impl::compile_direct_rules() {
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
}

// Every buffer the evaluation and the defuzzifiers use, and the state, at its final size.
void Engine::Impl::size_buffers(std::size_t max_depth, std::size_t max_acts, std::size_t max_events) {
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

}  // namespace frameplan::fuzzy
