// The compiled engine's public face (frameplan/fuzzy/engine.h): compiling, copying,
// names and indices, evaluation by pointer or by name, and the term chosen at a crisp
// value. The work is in Engine::Impl (engine_impl.h): compiled in engine_compile.cpp,
// evaluated in engine_evaluate.cpp, explained in engine_explain.cpp.
#include "frameplan/fuzzy/engine.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <string_view>

#include "compiled.h"
#include "engine_impl.h"
#include "frameplan/fuzzy/errors.h"

namespace frameplan::fuzzy {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

}  // namespace

std::string EngineSettings::validate() const {
  if (resolution < 1) return "resolution must be at least 1";
  if (!(tolerance > 0.0 && tolerance < 1.0)) return "tolerance must lie in (0, 1)";
  return {};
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

}  // namespace frameplan::fuzzy
