// Internal: the compiled engine's flat data (Engine::Impl) and its instruction, rule,
// input and output records, shared by the files that build it (engine_compile.cpp),
// evaluate it (engine_evaluate.cpp) and explain it (engine_explain.cpp). The rule
// interpreter is here, inline, because both the evaluation and the explanation run it.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "compiled.h"
#include "frameplan/fuzzy/engine.h"
#include "frameplan/fuzzy/knowledge_base.h"

namespace frameplan::fuzzy {

namespace internal {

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

}  // namespace internal

struct Engine::Impl {
  using ActiveTerm = internal::ActiveTerm;
  using CompiledTerm = internal::CompiledTerm;
  using Op = internal::Op;
  using Instruction = internal::Instruction;
  using Form = internal::Form;
  using CompiledRule = internal::CompiledRule;
  using RuleAct = internal::RuleAct;
  using CompiledInput = internal::CompiledInput;
  using CompiledOutput = internal::CompiledOutput;
  static constexpr std::uint32_t kGroupStart = internal::kGroupStart;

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
  internal::Scratch scratch;

  // State.
  std::vector<double> previous;
  std::vector<std::uint8_t> has_previous;
  std::vector<double> set_inputs;
  std::vector<double> last_outputs;

  // ---- Compiling (engine_compile.cpp): the knowledge base into the arrays above. ----
  void build(const KnowledgeBase& source, const EngineSettings& s);
  void compile_terms();
  std::uint32_t global_term(const std::string& variable, const std::string& term) const;
  void compile_rules(std::size_t& max_depth, std::vector<std::vector<RuleAct>>& per_output);
  void emit_code(const Rule& rule, std::size_t& max_depth);
  void compile_flat_form(CompiledRule& cr);
  void compile_min_max_form(const RuleBlock& block, const Rule& rule, CompiledRule& cr);
  void compile_outputs(const std::vector<std::vector<RuleAct>>& per_output, std::size_t& max_acts,
                       std::size_t& max_events);
  void compile_order();
  void compile_conclusions();
  void compile_output_shapes();
  void build_input_tables();
  void build_centroid_tables();
  void compile_direct_rules();
  void size_buffers(std::size_t max_depth, std::size_t max_acts, std::size_t max_events);

  // ---- Evaluating (engine_evaluate.cpp): no allocation unless explaining. ----
  EvalStatus evaluate(const double* in, double* out, Explanation* ex);
  // The steps of evaluate(), in order; inline there (defined in engine_evaluate.cpp).
  inline void fuzzify_inputs(const double* in, Explanation* ex);
  inline void fuzzify(const CompiledInput& ci, double x);
  inline void clear_activations();
  inline void fire_direct_rules();
  inline void fire_ordered_rules();
  inline void fire_ordered_block(std::size_t b);
  double evaluate_ordered_rule(std::uint32_t r);
  inline void mark_fast_outputs_fired();
  inline void fire_chained_rules(std::uint32_t o);
  inline double defuzzify_output(std::uint32_t o);
  void trigger(std::uint32_t r, double s);
  void add_activation(std::uint32_t o, std::uint32_t term, TNorm implication, double s);
  // Fast outputs: their degrees as an active list, for the general path and explanations.
  std::size_t activate_from_degrees(std::uint32_t o);
  // A rule's antecedent (below; the evaluation and the explanation both run it).
  inline double run_rule(std::uint32_t r);
  internal::OutputShape shape_of(const CompiledOutput& co, std::size_t count) const {
    return {terms.data(), poly_x.data(), poly_y.data(), poly_slope.data(), active.data() + co.act_begin, count,
            co.aggregation, co.minimum, co.maximum, output_vertices.data() + co.vertex_begin, co.vertex_count};
  }

  // ---- Explaining (engine_explain.cpp): what evaluate() did, step by step. ----
  void explain_input(std::size_t i, double given, double used, Explanation& ex) const;
  void explain_output(std::uint32_t o, double value, bool any_fired, bool defaulted, bool used_previous,
                      Explanation& ex);
  void explain_rules(Explanation& ex);

  // ---- Choosing a term (engine.cpp). ----
  void memberships(std::size_t o, double crisp, double* m) const;
  TermChoice choose(std::size_t o, double crisp) const;
};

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

}  // namespace frameplan::fuzzy
