#include "accuracy_sim.h"

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.h"
#include "frameplan/sim/accuracy.h"

namespace frameplan::cli {

int run_sim_accuracy(const std::string& subsystem, bool json) {
  std::vector<sim::AccuracyRow> rows;
  if (subsystem == "physics") {
    rows = sim::physics_accuracy(sim::PhysicsAccuracyOptions{});
  } else {
    rows = sim::particles_accuracy(sim::ParticleAccuracyOptions{});
  }
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& r : rows) {
      out.push_back({{"variant", subsystem + ".cpu." + r.level},
                     {"error", r.error},
                     {"error_measure", r.error_measure},
                     {"position_error_m", r.position_error_m},
                     {"velocity_error_mps", r.velocity_error_mps},
                     {"time_per_step_ms", 1e3 * r.time_per_step_s},
                     {"steps", r.steps}});
    }
    std::cout << nlohmann::json{{"subsystem", subsystem}, {"levels", out}}.dump(2) << "\n";
    return kExitOk;
  }
  std::printf("%s: error against the reference beside the time per step (CPU)\n",
              subsystem.c_str());
  if (!rows.empty()) std::printf("  error: %s\n", rows.front().error_measure.c_str());
  std::printf("  %-24s %12s %14s %14s %14s\n", "variant", "error", "position (m)", "velocity (m/s)",
              "ms per step");
  for (const auto& r : rows) {
    std::printf("  %-24s %12.5g %14.5g %14.5g %14.4f\n", (subsystem + ".cpu." + r.level).c_str(),
                r.error, r.position_error_m, r.velocity_error_mps, 1e3 * r.time_per_step_s);
  }
  return kExitOk;
}

}  // namespace frameplan::cli
