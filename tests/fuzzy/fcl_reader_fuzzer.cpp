// libFuzzer target for the FCL reader (scripts/fuzz.sh builds and runs it): any input must
// either read, or be rejected with an InputError; never crash, hang or leak. What reads is
// also written, read back and compiled, and a compiled engine is evaluated once, so the
// writer, the validator and the engine's compile step see fuzzed knowledge bases too.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "frameplan/fuzzy/engine.h"
#include "frameplan/fuzzy/fcl.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fz = frameplan::fuzzy;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  fz::KnowledgeBase kb;
  try {
    kb = fz::read_fcl(text, "fuzz.fcl");
  } catch (const fz::InputError&) {
    return 0;  // rejected with a message: fine
  }
  // What was read must write and read back, and compile.
  const fz::KnowledgeBase again = fz::read_fcl(fz::write_fcl(kb), "written.fcl");
  fz::Engine engine = fz::Engine::compile(again);
  std::vector<double> in(engine.input_count()), out(engine.output_count());
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = 0.5 * (kb.inputs[i].minimum + kb.inputs[i].maximum);
  engine.evaluate(in.data(), out.data());
  return 0;
}
