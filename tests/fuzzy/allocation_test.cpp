// Evaluation allocates nothing (docs/design.md decision 7): counted by replacing the global
// operator new for this test binary (under ASan, through its allocator hooks); the count
// is taken only inside the measured calls.
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "frameplan/fuzzy/engine.h"
#include "frameplan/fuzzy/fcl.h"

// GCC flags free() in a replaced operator delete as mismatched with operator new, but the
// replacement operator new above it allocates with malloc: the pair matches.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

namespace {
thread_local bool g_counting = false;
thread_local long g_allocations = 0;
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
// Under AddressSanitizer its allocator owns operator new; count through its hooks instead.
// From <sanitizer/allocator_interface.h> (not on GCC's include path here).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                        void (*free_hook)(const volatile void*));
namespace {
void count_malloc(const volatile void*, std::size_t) {
  if (g_counting) ++g_allocations;
}
void count_free(const volatile void*) {}
const int kHooksInstalled = __sanitizer_install_malloc_and_free_hooks(count_malloc, count_free);
}  // namespace
#else
void* operator new(std::size_t size) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif

namespace frameplan::fuzzy {
namespace {

long allocations_during(Engine& engine, const std::vector<double>& inputs, std::size_t cases) {
  std::vector<double> out(cases * engine.output_count());
  g_allocations = 0;
  g_counting = true;
  for (std::size_t c = 0; c < cases; ++c) engine.evaluate(inputs.data() + c * engine.input_count(), out.data());
  engine.evaluate_batch(inputs.data(), cases, out.data());
  g_counting = false;
  return g_allocations;
}

std::string kb(const std::string& method, const std::string& output_terms, const std::string& act) {
  return "FUNCTION_BLOCK a VAR_INPUT x : REAL; z : REAL; END_VAR VAR_OUTPUT y : REAL; c : REAL; END_VAR\n"
         "FUZZIFY x RANGE := (0 .. 10); TERM lo := Triangle 0 0 6; TERM hi := (4, 0) (10, 1); END_FUZZIFY\n"
         "FUZZIFY z RANGE := (0 .. 1); TERM n := Gaussian 0 0.3; TERM p := Sigmoid 0.5 10; END_FUZZIFY\n"
         "DEFUZZIFY y RANGE := (0 .. 1); " + output_terms + " METHOD : " + method + "; ACCU : MAX; END_DEFUZZIFY\n"
         "DEFUZZIFY c RANGE := (0 .. 1); TERM no := Ramp 1 0; TERM yes := Ramp 0 1; METHOD : COG; END_DEFUZZIFY\n"
         "RULEBLOCK r AND : MIN; ACT : " + act + ";\n"
         " RULE 1 : IF x IS lo AND z IS very n THEN y IS a;\n"
         " RULE 2 : IF x IS hi OR NOT (z IS p AND x IS lo) THEN y IS b WITH 0.7;\n"
         " RULE 3 : IF x IS hi THEN c IS yes; RULE 4 : IF x IS lo THEN c IS no;\n"
         " RULE 5 : IF c IS yes AND z IS p THEN y IS b;\n"
         "END_RULEBLOCK END_FUNCTION_BLOCK";
}

TEST(Allocation, EvaluationAllocatesNothing) {
  std::vector<double> inputs;
  for (int i = 0; i < 64; ++i) {
    inputs.push_back(i * 10.0 / 63);
    inputs.push_back((i * 7 % 64) / 63.0);
  }
  const std::string pl = "TERM a := Triangle 0 0.3 0.6; TERM b := Trapezoid 0.4 0.6 0.8 1;";
  const std::string smooth = "TERM a := Gaussian 0.3 0.1; TERM b := Bell 0.7 0.2 2;";
  const std::string singletons = "TERM a := 0.2; TERM b := 0.9;";
  struct Case {
    std::string name, fcl;
    EngineSettings settings;
  };
  EngineSettings sampled;
  sampled.mode = DefuzzificationMode::kSampled;
  const std::vector<Case> cases = {
      {"exact COG", kb("COG", pl, "MIN"), {}},          {"exact COA", kb("COA", pl, "PROD"), {}},
      {"exact MM", kb("MM", pl, "MIN"), {}},            {"adaptive COG", kb("COG", smooth, "MIN"), {}},
      {"adaptive COA", kb("COA", smooth, "PROD"), {}},  {"adaptive LM", kb("LM", smooth, "MIN"), {}},
      {"sampled COG", kb("COG", pl, "MIN"), sampled},   {"COGS", kb("COGS", singletons, "MIN"), {}},
  };
  for (const Case& c : cases) {
    Engine engine = Engine::compile(read_fcl(c.fcl), c.settings);
    EXPECT_EQ(allocations_during(engine, inputs, 64), 0) << c.name;
  }
}

TEST(Allocation, TheCounterCountsAllocations) {
  // The measurement itself must be able to fail.
  g_allocations = 0;
  g_counting = true;
  std::vector<int>* v = new std::vector<int>(100);
  g_counting = false;
  delete v;
  EXPECT_GE(g_allocations, 1);
}

}  // namespace
}  // namespace frameplan::fuzzy
