#include "accuracy_sim.h"

#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "command.h"
#include "frameplan/render/gpu_accuracy.h"
#include "frameplan/render/platform.h"
#include "frameplan/sim/accuracy.h"

namespace frameplan::cli {
namespace {

nlohmann::json rows_json(const std::string& prefix, const std::vector<sim::AccuracyRow>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : rows) {
    nlohmann::json row = {{"variant", prefix + r.level},
                          {"scene", r.scene},
                          {"error", r.error},
                          {"error_measure", r.error_measure},
                          {"position_error_m", r.position_error_m},
                          {"velocity_error_mps", r.velocity_error_mps},
                          {"time_per_step_ms", 1e3 * r.time_per_step_s},
                          {"steps", r.steps}};
    if (r.orientation_error_rad) row["orientation_error_rad"] = *r.orientation_error_rad;
    out.push_back(row);
  }
  return out;
}

void print_rows(const std::string& path, const std::string& prefix, const std::vector<sim::AccuracyRow>& rows) {
  bool orientation = false;
  for (const auto& r : rows) orientation = orientation || r.orientation_error_rad.has_value();
  std::printf("%s\n", path.c_str());
  if (!rows.empty()) std::printf("  error: %s\n", rows.front().error_measure.c_str());
  std::printf("  %-24s %12s %14s %14s", "variant", "error", "position (m)", "velocity (m/s)");
  if (orientation) std::printf(" %17s", "orientation (rad)");
  std::printf(" %14s\n", "ms per step");
  for (const auto& r : rows) {
    std::printf("  %-24s %12.5g %14.5g %14.5g", (prefix + r.level).c_str(), r.error, r.position_error_m,
                r.velocity_error_mps);
    if (orientation) {
      if (r.orientation_error_rad) {
        std::printf(" %17.5g", *r.orientation_error_rad);
      } else {
        std::printf(" %17s", "-");
      }
    }
    std::printf(" %14.4f\n", 1e3 * r.time_per_step_s);
  }
}

// One physics scene of the report: its options, what it holds, its CPU and GPU rows.
struct PhysicsScene {
  sim::PhysicsAccuracyOptions options;
  std::size_t bodies = 0, boxes = 0;
  std::vector<sim::AccuracyRow> cpu, gpu;
};

PhysicsScene measure_physics_scene(render::Platform& platform, const sim::PhysicsAccuracyOptions& options) {
  PhysicsScene s;
  s.options = options;
  for (const auto& b : options.bodies()) {
    ++s.bodies;
    s.boxes += b.shape == sim::physics::Shape::kBox ? 1 : 0;
  }
  // One reference (very_high at dt/16 on the CPU) for both devices.
  const sim::PhysicsState reference = sim::physics_reference(options);
  s.cpu = sim::physics_accuracy(options, &reference);
  s.gpu = render::gpu_physics_accuracy(platform, options, &reference);
  return s;
}

std::string describe(const PhysicsScene& s) {
  char text[200];
  std::snprintf(text, sizeof text, "%zu bodies (%zu boxes), %g m room, %g s at dt %g s", s.bodies, s.boxes,
                s.options.room_size_m(), s.options.duration_s, s.options.dt_s);
  return text;
}

}  // namespace

int run_sim_accuracy(const std::string& subsystem, bool json) {
  // The GPU rows run the compute-shader paths on the default platform (OSMesa); a platform
  // that cannot start throws PlatformError (exit status 1).
  std::unique_ptr<render::Platform> platform = render::create_platform(render::PlatformKind::kOsmesa);
  const std::string cpu_prefix = subsystem + ".cpu.", gpu_prefix = subsystem + ".gpu.";
  if (subsystem == "physics") {
    // Both scenes: the sphere room (the rows "levels" and "gpu_levels" have always held) and
    // the box room ("box_levels", "gpu_box_levels"); every row names its scene.
    const PhysicsScene spheres = measure_physics_scene(*platform, sim::PhysicsAccuracyOptions{});
    const PhysicsScene boxes = measure_physics_scene(*platform, sim::box_room_accuracy_options());
    if (json) {
      nlohmann::json scenes = nlohmann::json::array();
      for (const PhysicsScene* s : {&spheres, &boxes}) {
        scenes.push_back({{"scene", std::string(sim::to_string(s->options.which))},
                          {"bodies", s->bodies},
                          {"boxes", s->boxes},
                          {"room_size_m", s->options.room_size_m()},
                          {"duration_s", s->options.duration_s},
                          {"dt_s", s->options.dt_s}});
      }
      std::cout << nlohmann::json{{"subsystem", subsystem},
                                  {"levels", rows_json(cpu_prefix, spheres.cpu)},
                                  {"gpu_levels", rows_json(gpu_prefix, spheres.gpu)},
                                  {"box_levels", rows_json(cpu_prefix, boxes.cpu)},
                                  {"gpu_box_levels", rows_json(gpu_prefix, boxes.gpu)},
                                  {"scenes", scenes},
                                  {"gpu_renderer", platform->renderer()}}
                       .dump(2)
                << "\n";
      return kExitOk;
    }
    std::printf("%s: error against the reference beside the time per step\n", subsystem.c_str());
    for (const PhysicsScene* s : {&spheres, &boxes}) {
      std::printf("\nscene %s: %s\n", std::string(sim::to_string(s->options.which)).c_str(), describe(*s).c_str());
      print_rows("CPU", cpu_prefix, s->cpu);
      print_rows("GPU (" + platform->renderer() + ")", gpu_prefix, s->gpu);
    }
    return kExitOk;
  }
  const std::vector<sim::AccuracyRow> rows = sim::particles_accuracy(sim::ParticleAccuracyOptions{});
  const std::vector<sim::AccuracyRow> gpu_rows =
      render::gpu_particles_accuracy(*platform, sim::ParticleAccuracyOptions{});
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
  print_rows("GPU (" + platform->renderer() + ")", gpu_prefix, gpu_rows);
  return kExitOk;
}

}  // namespace frameplan::cli
