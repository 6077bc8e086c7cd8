// frameplan's compiled Mamdani engine against fuzzylite 6.0, in the same binary and run, on
// the same FCL: data/knowledge/shadows.fcl and a generated 3-input, 50-rule knowledge base.
// Single inferences and batches of 1024 (cycling through prepared inputs so caches do not
// flatter), and a full seven-subsystem decision over data/knowledge/*.fcl.
//
// frameplan computes the exact centroid; fuzzylite samples at its default resolution
// (IntegralDefuzzifier::defaultResolution(), 100).
//
//   build/<dir>/measure/frameplan_fuzzy_benchmark --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true   (one command line)
#include <benchmark/benchmark.h>

#include <array>
#include <map>
#include <filesystem>
#include <memory>
#include <random>
#include <sstream>

#include <fl/Headers.h>

#include "frameplan/model/composition.h"
#include "frameplan/model/models_file.h"
#include "frameplan/scene/scene_json.h"

#include "frameplan/fuzzy/engine.h"
#include "frameplan/fuzzy/fcl.h"

namespace {

namespace fz = frameplan::fuzzy;
namespace model = frameplan::model;
namespace scene = frameplan::scene;

constexpr std::size_t kPrepared = 1024;

std::string knowledge_dir() { return std::string(FRAMEPLAN_SOURCE_DIR) + "/data/knowledge/"; }

// A deterministic 3-input, 50-rule knowledge base: five triangles per input, seven output
// triangles, COG with MIN/MAX.
std::string generated_kb() {
  std::ostringstream f;
  f << "FUNCTION_BLOCK generated\nVAR_INPUT x0 : REAL; x1 : REAL; x2 : REAL; END_VAR\nVAR_OUTPUT y : REAL; END_VAR\n";
  for (int i = 0; i < 3; ++i) {
    f << "FUZZIFY x" << i << " RANGE := (0 .. 10);\n";
    for (int t = 0; t < 5; ++t) f << "  TERM t" << t << " := Triangle " << 2.5 * t - 2.5 << ' ' << 2.5 * t << ' ' << 2.5 * t + 2.5 << ";\n";
    f << "END_FUZZIFY\n";
  }
  f << "DEFUZZIFY y RANGE := (0 .. 1);\n";
  for (int t = 0; t < 7; ++t) f << "  TERM o" << t << " := Triangle " << (t - 1) / 6.0 << ' ' << t / 6.0 << ' ' << (t + 1) / 6.0 << ";\n";
  f << "  METHOD : COG; ACCU : MAX; DEFAULT := nan;\nEND_DEFUZZIFY\nRULEBLOCK rules AND : MIN; OR : MAX; ACT : MIN;\n";
  std::uint32_t s = 12345;
  const auto next = [&s](std::uint32_t n) {
    s = s * 1664525u + 1013904223u;
    return (s >> 16) % n;
  };
  for (int r = 0; r < 50; ++r) {
    f << "  RULE " << r + 1 << " : IF x0 IS t" << next(5) << " AND x1 IS t" << next(5) << " AND x2 IS t" << next(5)
      << " THEN y IS o" << next(7) << ";\n";
  }
  f << "END_RULEBLOCK\nEND_FUNCTION_BLOCK\n";
  return f.str();
}

// A deterministic chained knowledge base: 3 inputs, an intermediate output `load` concluded
// from them by 25 rules, and `y` concluded by 25 rules that read `load`'s terms beside the
// inputs (fuzzylite's reading: the term's activation degree so far).
std::string chained_kb() {
  std::ostringstream f;
  f << "FUNCTION_BLOCK chained\nVAR_INPUT x0 : REAL; x1 : REAL; x2 : REAL; END_VAR\n"
       "VAR_OUTPUT load : REAL; y : REAL; END_VAR\n";
  for (int i = 0; i < 3; ++i) {
    f << "FUZZIFY x" << i << " RANGE := (0 .. 10);\n";
    for (int t = 0; t < 5; ++t) f << "  TERM t" << t << " := Triangle " << 2.5 * t - 2.5 << ' ' << 2.5 * t << ' ' << 2.5 * t + 2.5 << ";\n";
    f << "END_FUZZIFY\n";
  }
  for (const char* out : {"load", "y"}) {
    f << "DEFUZZIFY " << out << " RANGE := (0 .. 1);\n";
    for (int t = 0; t < 5; ++t) f << "  TERM o" << t << " := Triangle " << (t - 1) / 4.0 << ' ' << t / 4.0 << ' ' << (t + 1) / 4.0 << ";\n";
    f << "  METHOD : COG; ACCU : MAX; DEFAULT := nan;\nEND_DEFUZZIFY\n";
  }
  f << "RULEBLOCK rules AND : MIN; OR : MAX; ACT : MIN;\n";
  std::uint32_t s = 777;
  const auto next = [&s](std::uint32_t n) {
    s = s * 1664525u + 1013904223u;
    return (s >> 16) % n;
  };
  for (int r = 0; r < 25; ++r) {
    f << "  RULE " << r + 1 << " : IF x0 IS t" << next(5) << " AND x1 IS t" << next(5) << " THEN load IS o" << next(5) << ";\n";
  }
  for (int r = 0; r < 25; ++r) {
    f << "  RULE " << r + 26 << " : IF load IS o" << next(5) << " AND x2 IS t" << next(5) << " THEN y IS o" << next(5) << ";\n";
  }
  f << "END_RULEBLOCK\nEND_FUNCTION_BLOCK\n";
  return f.str();
}

struct Subject {
  fz::KnowledgeBase kb;
  std::unique_ptr<fz::Engine> ours;
  std::unique_ptr<fl::Engine> theirs;
  std::vector<fl::InputVariable*> their_inputs;
  std::vector<fl::OutputVariable*> their_outputs;
  std::vector<double> inputs;  // kPrepared rows
  std::vector<double> outputs;
};

std::unique_ptr<Subject> make_subject(const std::string& fcl, const std::string& name) {
  auto s = std::make_unique<Subject>();
  s->kb = fz::read_fcl(fcl, name);
  s->ours = std::make_unique<fz::Engine>(fz::Engine::compile(s->kb));
  s->theirs.reset(fl::FclImporter().fromString(fz::write_fcl(s->kb)));
  for (const auto& in : s->kb.inputs) s->their_inputs.push_back(s->theirs->getInputVariable(in.name));
  for (const auto& out : s->kb.outputs) s->their_outputs.push_back(s->theirs->getOutputVariable(out.name));
  std::mt19937 rng(42);
  for (std::size_t c = 0; c < kPrepared; ++c) {
    for (const auto& in : s->kb.inputs) {
      std::uniform_real_distribution<double> u(in.minimum, in.maximum);
      s->inputs.push_back(u(rng));
    }
  }
  s->outputs.assign(kPrepared * s->kb.outputs.size(), 0.0);
  return s;
}

Subject* subject(const std::string& which, benchmark::State& state) {
  static std::map<std::string, std::unique_ptr<Subject>> cache;
  auto it = cache.find(which);
  if (it != cache.end()) return it->second.get();
  try {
    if (which == "generated") {
      cache[which] = make_subject(generated_kb(), "generated");
    } else if (which == "chained") {
      cache[which] = make_subject(chained_kb(), "chained");
    } else {
      const std::string path = knowledge_dir() + which + ".fcl";
      if (!std::filesystem::exists(path)) {
        state.SkipWithError(("missing " + path).c_str());
        return nullptr;
      }
      cache[which] = make_subject(fz::write_fcl(fz::read_fcl_file(path)), path);
    }
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return nullptr;
  }
  return cache[which].get();
}

void ours_single(benchmark::State& state, const std::string& which) {
  Subject* s = subject(which, state);
  if (s == nullptr) return;
  const std::size_t ni = s->kb.inputs.size(), no = s->kb.outputs.size();
  std::size_t c = 0;
  for (auto _ : state) {
    s->ours->evaluate(s->inputs.data() + c * ni, s->outputs.data() + c * no);
    benchmark::DoNotOptimize(s->outputs[c * no]);
    c = (c + 1) % kPrepared;
  }
  state.SetItemsProcessed(state.iterations());
}

void theirs_single(benchmark::State& state, const std::string& which) {
  Subject* s = subject(which, state);
  if (s == nullptr) return;
  const std::size_t ni = s->kb.inputs.size();
  std::size_t c = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < ni; ++i) s->their_inputs[i]->setValue(s->inputs[c * ni + i]);
    s->theirs->process();
    benchmark::DoNotOptimize(s->their_outputs[0]->getValue());
    c = (c + 1) % kPrepared;
  }
  state.SetItemsProcessed(state.iterations());
}

void ours_batch(benchmark::State& state, const std::string& which) {
  Subject* s = subject(which, state);
  if (s == nullptr) return;
  for (auto _ : state) {
    s->ours->evaluate_batch(s->inputs.data(), kPrepared, s->outputs.data());
    benchmark::DoNotOptimize(s->outputs.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kPrepared);
}

void theirs_batch(benchmark::State& state, const std::string& which) {
  Subject* s = subject(which, state);
  if (s == nullptr) return;
  const std::size_t ni = s->kb.inputs.size();
  for (auto _ : state) {
    for (std::size_t c = 0; c < kPrepared; ++c) {
      for (std::size_t i = 0; i < ni; ++i) s->their_inputs[i]->setValue(s->inputs[c * ni + i]);
      s->theirs->process();
      benchmark::DoNotOptimize(s->their_outputs[0]->getValue());
    }
  }
  state.SetItemsProcessed(state.iterations() * kPrepared);
}

constexpr std::array<const char*, 7> kSubsystems = {"shadows",  "shading", "illumination", "reflection",
                                                    "physics",  "particles", "post"};

// One full decision: every subsystem's knowledge base evaluated once.
void seven_subsystems(benchmark::State& state, bool fuzzylite) {
  std::vector<Subject*> all;
  for (const char* name : kSubsystems) {
    Subject* s = subject(name, state);
    if (s == nullptr) return;
    all.push_back(s);
  }
  std::size_t c = 0;
  for (auto _ : state) {
    for (Subject* s : all) {
      const std::size_t ni = s->kb.inputs.size(), no = s->kb.outputs.size();
      if (fuzzylite) {
        for (std::size_t i = 0; i < ni; ++i) s->their_inputs[i]->setValue(s->inputs[c * ni + i]);
        s->theirs->process();
        benchmark::DoNotOptimize(s->their_outputs[0]->getValue());
      } else {
        s->ours->evaluate(s->inputs.data() + c * ni, s->outputs.data() + c * no);
        benchmark::DoNotOptimize(s->outputs[c * no]);
      }
    }
    c = (c + 1) % kPrepared;
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK_CAPTURE(ours_single, shadows, std::string("shadows"));
BENCHMARK_CAPTURE(theirs_single, shadows, std::string("shadows"));
BENCHMARK_CAPTURE(ours_single, generated_3in_50rules, std::string("generated"));
BENCHMARK_CAPTURE(theirs_single, generated_3in_50rules, std::string("generated"));
BENCHMARK_CAPTURE(ours_batch, shadows, std::string("shadows"));
BENCHMARK_CAPTURE(theirs_batch, shadows, std::string("shadows"));
BENCHMARK_CAPTURE(ours_batch, generated_3in_50rules, std::string("generated"));
BENCHMARK_CAPTURE(theirs_batch, generated_3in_50rules, std::string("generated"));
BENCHMARK_CAPTURE(ours_single, chained_3in_50rules, std::string("chained"));
BENCHMARK_CAPTURE(theirs_single, chained_3in_50rules, std::string("chained"));
BENCHMARK_CAPTURE(seven_subsystems, frameplan, false);
BENCHMARK_CAPTURE(seven_subsystems, fuzzylite, true);

// The model half of a decision from the fact database (validate/decide.h): one round's
// predictions for data/scenes/every_subsystem.json, the frame with the selection in place
// and, per subsystem whose rules read higher_overburdens or smoothness_drop, the frame
// with that subsystem at its top variant (seven frames), with the shipped models. The
// inference half is seven_subsystems above.
void model_facts(benchmark::State& state) {
  static const model::ModelsFile models =
      model::read_models_file(std::string(FRAMEPLAN_SOURCE_DIR) + "/data/models/default.json");
  static const scene::SceneSpec spec =
      scene::load_scene_file(std::string(FRAMEPLAN_SOURCE_DIR) + "/data/scenes/every_subsystem.json");
  using S = scene::Subsystem;
  const std::map<S, std::string> state_now = {
      {S::kShadows, "shadow_map"}, {S::kShading, "low"}, {S::kIllumination, "low"}, {S::kReflection, "low"},
      {S::kPhysics, "cpu.off"},    {S::kParticles, "cpu.low"}, {S::kPost, "low"}};
  const std::map<S, std::string> tops = {{S::kShading, "very_high"},   {S::kIllumination, "high"},
                                         {S::kReflection, "high"},     {S::kPhysics, "cpu.very_high"},
                                         {S::kParticles, "cpu.very_high"}, {S::kPost, "high"}};
  for (auto _ : state) {
    double sum = model::predict_frame(models, spec, state_now).frame_ms;
    for (const auto& [sub, top] : tops) {
      std::map<S, std::string> with_top = state_now;
      with_top[sub] = top;
      sum += model::predict_frame(models, spec, with_top).frame_ms;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(model_facts);

}  // namespace

BENCHMARK_MAIN();
