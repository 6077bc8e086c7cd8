// The simulation harness: measures a physics or particles configuration of a sweep
// (variants physics.cpu.* / particles.cpu.*) by stepping the real simulation, as the frame
// harness measures frames (thesis 4.3.5-4.3.6, claims PH, PA, C10, C11).
//
// One sample is one simulation step of 1 / budget_fps seconds (one step per frame: the
// physics or particle cost the subsystem adds to a frame), timed on the wall clock.
//   physics:   the N-spheres-in-a-box scene (sim/physics/scenes.h), N = spec.objects,
//              seeded with spec.seed, at the variant's level.
//   particles: one emitter holding spec.particles particles at very_high (a burst, living
//              for ever, so the count is steady while timing); the level keeps
//              (1 - reduction) of them (sim/particles/settings.h).
// Warm-up steps are dropped; steps are then taken in batches of min_frames until the
// median's 95% interval is within target_relative_ci or max_frames is reached, like the
// frame harness. The physics scene is not steady: the spheres fall and pile up, and a
// step's cost grows as they do, so a row's median would depend on where the stopping rule
// ended; data/sweeps/physics.json measures a fixed window (min_frames = max_frames = 120
// after 10 warm-up steps), which makes twice-run rows agree far better
// (data/perf/84017e46351272e3/README.md, Physics). GPU variants run the compute-shader
// paths (render/physics/gpu_world.h,
// render/particles/gpu_particles.h) on `platform`, each step timed to its end on the GPU;
// the GPU physics path simulates spheres only (the sweep scene is spheres).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "frameplan/measure/stats.h"
#include "frameplan/measure/sweep.h"
#include "frameplan/render/platform.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::measure {

struct SimStep {
  double step_ms = 0;
  double cpu_utilisation = 0;   // share of all cores busy in this process during the step
  std::int64_t work = 0;        // physics: contact solves; particles: particle updates
  std::int64_t contacts = 0;    // physics only
  std::int64_t live = 0;        // bodies or live particles
};

struct SimMeasurement {
  std::string subsystem;        // "physics" or "particles"
  std::string device;           // "cpu" or "gpu"
  std::string level;            // "high", ...
  int threads = 0;              // OpenMP threads the CPU path ran with
  std::vector<SimStep> steps;   // the timed steps (warm-up dropped)
  Summary step_ms;
  // The host probe (host_probe.h) timed after each batch of steps (a step can take a few
  // microseconds, less than the probe): how fast the host ran meanwhile.
  Summary host_probe_ms;
  bool converged = false;
  bool noisy = false;
  double cpu_utilisation_min = 0, cpu_utilisation_max = 0, cpu_utilisation_avg = 0;
};

// True for the subsystems this harness measures.
bool is_simulation_subsystem(const std::string& subsystem);

// `variant` is "physics.cpu.high" or the like. Throws std::invalid_argument for a variant
// it cannot measure (named) or bad values in the spec; render::PlatformError when a GPU
// variant's platform cannot start.
SimMeasurement measure_simulation(const scene::SceneSpec& spec, const std::string& variant,
                                  const RepetitionPolicy& repetition,
                                  render::PlatformKind platform = render::PlatformKind::kOsmesa);

}  // namespace frameplan::measure
