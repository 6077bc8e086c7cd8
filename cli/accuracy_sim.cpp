#include "accuracy_sim.h"

#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.h"
#include "frameplan/render/gpu_accuracy.h"
#include "frameplan/render/platform.h"
#include "frameplan/sim/accuracy.h"

namespace frameplan::cli {
namespace {

nlohmann::json rows_json(const std::string& prefix, const std::vector<sim::AccuracyRow>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : rows) {
    out.push_back({{"variant", prefix + r.level},
                   {"error", r.error},
                   {"error_measure", r.error_measure},
                   {"position_error_m", r.position_error_m},
                   {"velocity_error_mps", r.velocity_error_mps},
                   {"time_per_step_ms", 1e3 * r.time_per_step_s},
                   {"steps", r.steps}});
  }
  return out;
}

void print_rows(const char* path, const std::string& prefix, const std::vector<sim::AccuracyRow>& rows) {
  std::printf("%s\n", path);
  if (!rows.empty()) std::printf("  error: %s\n", rows.front().error_measure.c_str());
  std::printf("  %-24s %12s %14s %14s %14s\n", "variant", "error", "position (m)", "velocity (m/s)",
              "ms per step");
  for (const auto& r : rows) {
    std::printf("  %-24s %12.5g %14.5g %14.5g %14.4f\n", (prefix + r.level).c_str(), r.error, r.position_error_m,
                r.velocity_error_mps, 1e3 * r.time_per_step_s);
  }
}

}  // namespace

int run_sim_accuracy(const std::string& subsystem, bool json) {
  std::vector<sim::AccuracyRow> rows, gpu_rows;
  // The GPU rows run the compute-shader paths on the default platform (OSMesa); a platform
  // that cannot start throws PlatformError (exit status 1).
  std::unique_ptr<render::Platform> platform = render::create_platform(render::PlatformKind::kOsmesa);
  if (subsystem == "physics") {
    rows = sim::physics_accuracy(sim::PhysicsAccuracyOptions{});
    gpu_rows = render::gpu_physics_accuracy(*platform, sim::PhysicsAccuracyOptions{});
  } else {
    rows = sim::particles_accuracy(sim::ParticleAccuracyOptions{});
    gpu_rows = render::gpu_particles_accuracy(*platform, sim::ParticleAccuracyOptions{});
  }
  const std::string cpu_prefix = subsystem + ".cpu.", gpu_prefix = subsystem + ".gpu.";
  if (json) {
    std::cout << nlohmann::json{{"subsystem", subsystem},
                                {"levels", rows_json(cpu_prefix, rows)},
                                {"gpu_levels", rows_json(gpu_prefix, gpu_rows)},
                                {"gpu_renderer", platform->renderer()}}
                     .dump(2)
              << "\n";
    return kExitOk;
  }
  std::printf("%s: error against the reference beside the time per step\n", subsystem.c_str());
  print_rows("CPU", cpu_prefix, rows);
  print_rows(("GPU (" + platform->renderer() + ")").c_str(), gpu_prefix, gpu_rows);
  return kExitOk;
}

}  // namespace frameplan::cli
