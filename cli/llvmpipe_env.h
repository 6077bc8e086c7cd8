// Real runs next to models: render the way the models' rows were measured.
//
// llvmpipe's thread count (LP_NUM_THREADS) is part of the machine a model describes: one
// rasterizing thread makes frames slower than the default of one per core, but measured
// frames far more repeatable (data/perf/84017e46351272e3/README.md, "Why one rasterizing
// thread").
// Mesa reads the variable once, when the process's first GL context is made, so this is
// called before that.
#pragma once

#include <iosfwd>
#include <string>

namespace CLI {
class App;
}
namespace frameplan::model {
struct ModelsFile;
}

namespace frameplan::cli {

// LP_NUM_THREADS unset here and recorded in the models: sets it to the models' value and
// says so on `log`. Set here to a different value, or the models' rows pinned to other
// CPUs than this process may use: says on `log` that real and model frame times are from
// different set-ups. Otherwise silent.
void match_models_llvmpipe_threads(const model::ModelsFile& models, std::ostream& log);

// The models' rows were measured with the heap kept resident (measure/heap.h): keeps it
// so here too, before the first GL context, and says so on `log`.
void match_models_heap(const model::ModelsFile& models, std::ostream& log);

// `--heap resident|trim` for commands that render (bench, run): what the C library does
// with the memory the renderer frees. apply_heap_option runs before the first GL context.
void add_heap_option(CLI::App& command, std::string& heap);
void apply_heap_option(const std::string& heap);

// The models were fitted on another CPU or core count than this machine's
// (model::machine_differences): says so on `log`, once per difference, as "note: ...".
// predict, plan, validate and report call it: their model times are that machine's.
void note_models_machine(const model::ModelsFile& models, std::ostream& log);

}  // namespace frameplan::cli
