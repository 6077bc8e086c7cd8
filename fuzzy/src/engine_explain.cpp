// The engine's explanations: what one evaluation did, step by step (each input's
// memberships, each output's activations, shape, choice and fallbacks, each rule's
// antecedent and strength). evaluate() calls these only when asked for an explanation, so
// they may allocate; the hot path never reaches them.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "compiled.h"
#include "engine_impl.h"
#include "frameplan/fuzzy/errors.h"
#include "frameplan/fuzzy/explanation.h"
#include "frameplan/fuzzy/fcl.h"

namespace frameplan::fuzzy {
void Engine::Impl::explain_input(std::size_t i, double given, double used, Explanation& ex) const {
  const CompiledInput& ci = inputs[i];
  InputExplanation ie;
  ie.variable = input_names[i];
  ie.value = given;
  ie.used_value = used;
  ie.clamped = used != given;
  for (std::uint32_t t = 0; t < ci.term_count; ++t)
    ie.memberships.push_back({kb.inputs[i].terms[t].name, mu[ci.term_begin + t]});
  ex.inputs.push_back(std::move(ie));
}

void Engine::Impl::explain_output(std::uint32_t o, double value, bool any_fired, bool defaulted, bool used_previous,
                                  Explanation& ex) {
  const CompiledOutput& co = outputs[o];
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
  ex.outputs.push_back(std::move(oe));
}

// Every rule's antecedent and strength (a rule the evaluation did not run is run for the
// record); the outputs back in declaration order.
void Engine::Impl::explain_rules(Explanation& ex) {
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
    ex.rules.push_back(std::move(re));
  }
  // Outputs in declaration order, not evaluation order.
  std::sort(ex.outputs.begin(), ex.outputs.end(), [&](const OutputExplanation& a, const OutputExplanation& b) {
    return std::find(output_names.begin(), output_names.end(), a.variable) <
           std::find(output_names.begin(), output_names.end(), b.variable);
  });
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
