// The engine's interpreter: one evaluation of the compiled arrays (engine_impl.h), in
// steps: fuzzify the inputs, fire the rules (a tight pass over the direct rules, or every
// rule in order by its block's activation method), then per output fire its chained rules,
// defuzzify, and settle its value (default, previous value, range lock, crisp chaining).
// Nothing here allocates unless an explanation is asked for; the steps are inline in
// evaluate(), one function as far as the compiler is concerned.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "compiled.h"
#include "engine_impl.h"

namespace frameplan::fuzzy {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
// fuzzylite compares degrees to 1e-6 (its macheps): a rule fires above it.
constexpr double kEps = 1e-6;

}  // namespace

EvalStatus Engine::Impl::evaluate(const double* in, double* out, Explanation* ex) {
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (std::isnan(in[i])) {
      std::fill(out, out + outputs.size(), kNan);
      return EvalStatus::kNanInput;
    }
  }
  fuzzify_inputs(in, ex);
  clear_activations();
  fire_direct_rules();
  if (ordered) fire_ordered_rules();
  mark_fast_outputs_fired();
  for (std::uint32_t o : order) {
    const CompiledOutput& co = outputs[o];
    fire_chained_rules(o);
    const bool any_fired = fired[o] != 0;
    if (co.fast && ex != nullptr) activate_from_degrees(o);
    double value = any_fired ? defuzzify_output(o) : kNan;
    bool used_previous = false;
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
    if (ex != nullptr) explain_output(o, value, any_fired, defaulted, used_previous, *ex);
  }
  if (ex != nullptr) explain_rules(*ex);
  return EvalStatus::kOk;
}

[[gnu::always_inline]] inline void Engine::Impl::fuzzify_inputs(const double* in, Explanation* ex) {
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const CompiledInput& ci = inputs[i];
    const double x = std::clamp(in[i], ci.minimum, ci.maximum);
    fuzzify(ci, x);
    if (ex != nullptr) explain_input(i, in[i], x, *ex);
  }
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

// A new epoch for the rule stamps; no output activated yet.
[[gnu::always_inline]] inline void Engine::Impl::clear_activations() {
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
}

// Rules on inputs only, in one tight pass, each firing rule straight into its outputs'
// activations; chained rules wait for the outputs they use. Their strengths are not kept
// (an explanation runs them again). Fast outputs' `fired` is set after the loop from their
// degrees (> 0 exactly when a rule concluding on them fired), so the loop stores only doubles.
[[gnu::always_inline]] inline void Engine::Impl::fire_direct_rules() {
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

// fuzzylite's order: an output term read by a rule holds the aggregate of the degrees the
// rules before it added to it.
[[gnu::always_inline]] inline void Engine::Impl::fire_ordered_rules() {
  for (const CompiledOutput& co : outputs) {
    if (co.chained) std::fill(mu.begin() + co.term_begin, mu.begin() + co.term_begin + co.term_count, 0.0);
  }
  for (std::size_t b = 0; b < block_activation.size(); ++b) fire_ordered_block(b);
}

// An ordered rule's antecedent, recorded, and its weighted degree.
double Engine::Impl::evaluate_ordered_rule(std::uint32_t r) {
  const double a = run_rule(r);
  antecedent[r] = a;
  strength[r] = 0.0;
  stamp[r] = epoch;
  return rules[r].weight * a;
}

// One rule block, ordered: its rules fire by the block's activation method.
[[gnu::always_inline]] inline void Engine::Impl::fire_ordered_block(std::size_t b) {
  const Activation& act = block_activation[b];
  const std::uint32_t rb = block_begin[b], re = block_begin[b + 1];
  switch (act.kind) {
    case Activation::Kind::kGeneral:
      for (std::uint32_t r = rb; r < re; ++r) {
        const double s = evaluate_ordered_rule(r);
        if (s > 0.0) trigger(r, s);
      }
      break;
    case Activation::Kind::kFirst:
    case Activation::Kind::kLast: {
      int fired_rules = 0;
      const bool first = act.kind == Activation::Kind::kFirst;
      for (std::uint32_t k = 0; k < re - rb; ++k) {
        const std::uint32_t r = first ? rb + k : re - 1 - k;
        const double s = evaluate_ordered_rule(r);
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
        const double s = evaluate_ordered_rule(r);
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
        strength[r] = evaluate_ordered_rule(r);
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
        const double s = evaluate_ordered_rule(r);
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

// Fast outputs: fired exactly when a degree is above zero.
[[gnu::always_inline]] inline void Engine::Impl::mark_fast_outputs_fired() {
  for (std::uint32_t o = 0; o < outputs.size(); ++o) {
    const CompiledOutput& co = outputs[o];
    if (!co.fast) continue;
    for (std::uint32_t t = co.term_begin; t < co.term_begin + co.term_count; ++t) {
      if (degrees[t] > 0.0) fired[o] = 1;
    }
  }
}

// Crisp chaining: the rules reading other outputs, now that those are known.
[[gnu::always_inline]] inline void Engine::Impl::fire_chained_rules(std::uint32_t o) {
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
}

// A fired output's crisp value, nan when its shape is empty.
[[gnu::always_inline]] inline double Engine::Impl::defuzzify_output(std::uint32_t o) {
  const CompiledOutput& co = outputs[o];
  double value = kNan;
  if (co.fast) {
    const internal::CentroidTable table{centroid_bp.data() + co.table_begin,
                                        centroid_entry_begin.data() + co.table_begin, centroid_entries.data(),
                                        co.table_count};
    value = internal::table_centroid(table, degrees.data(), scratch);
    if (std::isnan(value)) {  // zero area: spikes only (the general path knows them)
      value = internal::defuzzify_shape(shape_of(co, activate_from_degrees(o)), co.method,
                                        internal::Method::kExact, co.exact, settings.resolution,
                                        settings.tolerance, scratch);
    }
  } else if (co.singleton) {
    value = internal::defuzzify_singletons(terms.data() + co.term_begin, degrees.data() + co.term_begin,
                                           co.term_count, co.method);
  } else {
    const internal::Method how = settings.mode == DefuzzificationMode::kSampled ? internal::Method::kSampled
                                                                              : internal::Method::kExact;
    value = internal::defuzzify_shape(shape_of(co, active_count[o]), co.method, how, co.exact, settings.resolution,
                                      settings.tolerance, scratch);
  }
  return value;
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

}  // namespace frameplan::fuzzy
