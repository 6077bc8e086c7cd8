// The physics and particle half of `frameplan accuracy`: per quality level, the error
// against the reference beside the time per step (sim/accuracy.h says how each is made).
#pragma once

#include <string>

namespace frameplan::cli {

// subsystem is "physics" or "particles"; prints a table, or one JSON document.
int run_sim_accuracy(const std::string& subsystem, bool json);

}  // namespace frameplan::cli
