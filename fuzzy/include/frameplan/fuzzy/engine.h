// The compiled Mamdani engine: a knowledge base flattened into arrays, evaluated with no
// allocation and no virtual call per term or per sample (docs/design.md decision 7).
//
//   KnowledgeBase kb = read_fcl_file("data/knowledge/shadows.fcl");
//   Engine engine = Engine::compile(kb);
//   engine.set_input("dynamic_lights", 9);
//   engine.set_input("caster_distance", 12);
//   engine.process();
//   std::string_view variant = engine.chosen_term("shadows");   // "chan_durand"
//
// Hot path: evaluate(inputs, outputs) with inputs in input_index() order; evaluate_batch()
// for many fact vectors at once. An input outside its range is clamped to it; a nan input
// is an error (the status says so; the by-name calls throw). No rule fired: the output's
// DEFAULT (or, with "| NC", its previous value), or nan when it has none.
//
// Exact defuzzification (the default) integrates piecewise-linear shapes in closed form
// and other shapes adaptively to `tolerance` times the output range; kSampled reproduces
// fuzzylite's sampled defuzzifiers at `resolution` samples, for comparison with it.
//
// An Engine keeps per-evaluation state (scratch buffers, previous values for "| NC"), so
// one object is not to be shared between threads: copy it per thread.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "frameplan/fuzzy/knowledge_base.h"

namespace frameplan::fuzzy {

struct Explanation;

enum class DefuzzificationMode { kExact, kSampled };

struct EngineSettings {
  DefuzzificationMode mode = DefuzzificationMode::kExact;
  // kSampled: number of samples over the output range (fuzzylite's default is 100).
  int resolution = 100;
  // Adaptive integration (non-piecewise-linear shapes or norms): the crisp value's error
  // bound as a fraction of the output range.
  double tolerance = 1e-9;
  // How chained antecedents read an output (knowledge_base.h Chaining); unset: as the
  // knowledge base says (fuzzylite's activation degree unless its FCL asks for crisp).
  std::optional<Chaining> chaining;

  // What is wrong, or empty.
  std::string validate() const;
};

enum class EvalStatus { kOk, kNanInput };

// The output term chosen at a crisp value: the term with the highest membership there (for
// singleton outputs, the nearest singleton, with membership 1 - distance / range), the
// runner-up, and the margin between their memberships. best < 0 when the value is nan.
struct TermChoice {
  int best = -1;
  int runner_up = -1;
  double best_membership = 0.0;
  double runner_up_membership = 0.0;
  double margin = 0.0;
};

class Engine {
 public:
  // Validates and compiles; throws InputError (see KnowledgeBase::validate) and for bad
  // settings.
  static Engine compile(const KnowledgeBase& kb, const EngineSettings& settings = {});

  Engine(const Engine& other);
  Engine& operator=(const Engine& other);
  Engine(Engine&&) noexcept;
  Engine& operator=(Engine&&) noexcept;
  ~Engine();

  std::size_t input_count() const;
  std::size_t output_count() const;
  const std::string& input_name(std::size_t i) const;
  const std::string& output_name(std::size_t i) const;
  // -1 when there is no such variable.
  int input_index(std::string_view name) const;
  int output_index(std::string_view name) const;
  std::size_t term_count(std::size_t output) const;
  const std::string& term_name(std::size_t output, std::size_t term) const;
  const KnowledgeBase& knowledge_base() const;
  const EngineSettings& settings() const;

  // ---- Hot path: no allocation, no exception. ----
  // inputs[input_count()] -> outputs[output_count()]. On kNanInput every output is nan.
  EvalStatus evaluate(const double* inputs, double* outputs);
  // count cases, row-major (case i's inputs at inputs + i * input_count()). Returns how
  // many cases had a nan input (their outputs are nan).
  std::size_t evaluate_batch(const double* inputs, std::size_t count, double* outputs);

  // ---- By name. ----
  // Throws InputError for an unknown name.
  void set_input(std::string_view name, double value);
  // Evaluates the inputs set so far (unset inputs are nan); throws InputError naming a
  // nan input.
  void process();
  double output(std::string_view name) const;
  double output(std::size_t i) const;
  // The chosen term's name for the last evaluation (empty when the output is nan).
  std::string_view chosen_term(std::string_view output) const;
  TermChoice choose_term(std::size_t output, double crisp) const;
  // memberships[term_count(output)]: each output term's membership at crisp (the measure
  // choose_term() ranks by).
  void term_memberships(std::size_t output, double crisp, double* memberships) const;

  // Forget the previous values kept for "DEFAULT ... | NC".
  void reset();

  // Evaluates like evaluate() and records every step (allocates; not for hot loops).
  // Throws InputError for a nan input.
  Explanation explain(const double* inputs) const;

 private:
  struct Impl;
  explicit Engine(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace frameplan::fuzzy
