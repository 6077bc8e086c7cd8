// The physics and particle half of `frameplan accuracy`: per quality level, the error
// against the reference beside the time per step (sim/accuracy.h says how each is made).
// Physics: two scenes, the sphere room and the box room (spheres and oriented boxes), each on
// the CPU and the GPU against one CPU reference per scene; in JSON the sphere-room rows stay
// in "levels" / "gpu_levels" (what validate/figures_accuracy.h reads), the box-room rows are in
// "box_levels" / "gpu_box_levels", every row carries "scene", and box rows
// "orientation_error_rad".
#pragma once

#include <string>

namespace frameplan::cli {

// subsystem is "physics" or "particles"; prints a table, or one JSON document.
int run_sim_accuracy(const std::string& subsystem, bool json);

}  // namespace frameplan::cli
