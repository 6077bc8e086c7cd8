#include "frameplan/measure/sim_harness.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <stdexcept>

#include "frameplan/measure/host_probe.h"
#include "frameplan/measure/system_monitor.h"
#include "frameplan/render/particles/gpu_particles.h"
#include "frameplan/render/physics/gpu_world.h"
#include "frameplan/render/platform.h"
#include "frameplan/sim/particles/particle_system.h"
#include "frameplan/sim/physics/scenes.h"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace frameplan::measure {
namespace {

// The process's CPU time, user + system, all threads (system_monitor.h).
double process_cpu_seconds() { return read_cpu_clock().process_cpu_s; }

int omp_threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

// Steps `step` (which fills a SimStep's work fields) through the repetition policy.
template <typename StepFn>
void repeat(const RepetitionPolicy& rep, SimMeasurement& out, StepFn&& step) {
  const double cores = usable_cores();
  SimStep scratch;
  for (int i = 0; i < rep.warmup_frames; ++i) step(scratch);
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(rep.max_frames));
  out.steps.reserve(static_cast<std::size_t>(rep.max_frames));
  std::vector<double> probes;
  while (static_cast<int>(out.steps.size()) < rep.max_frames) {
    const int batch = std::min(rep.min_frames, rep.max_frames - static_cast<int>(out.steps.size()));
    for (int i = 0; i < batch; ++i) {
      SimStep s;
      const double cpu0 = process_cpu_seconds();
      const auto t0 = std::chrono::steady_clock::now();
      step(s);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      s.step_ms = wall * 1e3;
      s.cpu_utilisation = wall > 0 ? std::clamp((process_cpu_seconds() - cpu0) / (wall * cores), 0.0, 1.0) : 0.0;
      out.steps.push_back(s);
      times.push_back(s.step_ms);
    }
    probes.push_back(host_probe_ms());
    out.step_ms = summarize(times);
    if (static_cast<int>(out.steps.size()) >= rep.min_frames &&
        out.step_ms.relative_half_width() <= rep.target_relative_ci) {
      out.converged = true;
      break;
    }
  }
  out.noisy = out.step_ms.relative_half_width() > rep.noisy_relative_ci;
  out.host_probe_ms = summarize(probes);
  double lo = 1, hi = 0, sum = 0;
  for (const SimStep& s : out.steps) {
    lo = std::min(lo, s.cpu_utilisation);
    hi = std::max(hi, s.cpu_utilisation);
    sum += s.cpu_utilisation;
  }
  if (!out.steps.empty()) {
    out.cpu_utilisation_min = lo;
    out.cpu_utilisation_max = hi;
    out.cpu_utilisation_avg = sum / static_cast<double>(out.steps.size());
  }
}

void measure_physics(const scene::SceneSpec& spec, const RepetitionPolicy& rep, double dt,
                     render::PlatformKind platform_kind, SimMeasurement& out) {
  sim::physics::SphereRoomScene scene;
  scene.bodies = spec.objects;
  scene.seed = spec.seed;
  sim::physics::PhysicsSettings settings;
  settings.level = sim::physics::parse_physics_level(out.level);
  if (out.device == "gpu") {
    // Compute shaders (render/physics/gpu_world.h); a step is timed to glFinish.
    const std::unique_ptr<render::Platform> platform = render::create_platform(platform_kind);
    settings.room_size_m = scene.room_size_m;
    render::physics::GpuWorld world(*platform, settings, sim::physics::sphere_room_bodies(scene));
    repeat(rep, out, [&](SimStep& s) {
      world.step(dt);
      world.finish();
      s.contacts = static_cast<std::int64_t>(world.contact_count());
      s.live = static_cast<std::int64_t>(world.body_count());
    });
    return;
  }
  sim::physics::World world = sim::physics::make_sphere_room(scene, settings);
  out.threads = omp_threads();
  repeat(rep, out, [&](SimStep& s) {
    world.reset_counters();
    world.step(dt);
    s.work = static_cast<std::int64_t>(world.counters().contact_solves);
    s.contacts = static_cast<std::int64_t>(world.contact_count());
    s.live = static_cast<std::int64_t>(world.body_count());
  });
}

void measure_particles(const scene::SceneSpec& spec, const RepetitionPolicy& rep, double dt,
                       render::PlatformKind platform_kind, SimMeasurement& out) {
  sim::particles::ParticleSettings settings;
  settings.level = sim::particles::parse_particle_level(out.level);
  settings.seed = spec.seed;
  if (out.device == "gpu") {
    // Compute shaders (render/particles/gpu_particles.h); a step reads back the live counts,
    // so it ends when the GPU's work does.
    const std::unique_ptr<render::Platform> platform = render::create_platform(platform_kind);
    render::particles::GpuParticleSystem system(*platform, settings);
    if (spec.particles > 0) system.add_emitter(sim::particles::steady_emitter(spec.particles));
    system.step(dt);
    repeat(rep, out, [&](SimStep& s) {
      const std::uint64_t before = system.counters().updated;
      system.step(dt);
      s.work = static_cast<std::int64_t>(system.counters().updated - before);
      s.live = static_cast<std::int64_t>(system.count());
    });
    return;
  }
  sim::particles::ParticleSystem system(settings);
  if (spec.particles > 0) system.add_emitter(sim::particles::steady_emitter(spec.particles));
  system.step(dt);  // the burst
  out.threads = omp_threads();
  repeat(rep, out, [&](SimStep& s) {
    const std::uint64_t before = system.counters().updated;
    system.step(dt);
    s.work = static_cast<std::int64_t>(system.counters().updated - before);
    s.live = static_cast<std::int64_t>(system.count());
  });
}

}  // namespace

bool is_simulation_subsystem(const std::string& subsystem) {
  return subsystem == "physics" || subsystem == "particles";
}

SimMeasurement measure_simulation(const scene::SceneSpec& spec, const std::string& variant,
                                  const RepetitionPolicy& repetition, render::PlatformKind platform) {
  if (const std::string problem = repetition.validate(); !problem.empty()) {
    throw std::invalid_argument("repetition: " + problem);
  }
  SimMeasurement out;
  const std::size_t a = variant.find('.');
  const std::size_t b = a == std::string::npos ? a : variant.find('.', a + 1);
  if (b == std::string::npos) {
    throw std::invalid_argument(variant + ": expected subsystem.device.level, e.g. physics.cpu.high");
  }
  out.subsystem = variant.substr(0, a);
  out.device = variant.substr(a + 1, b - a - 1);
  out.level = variant.substr(b + 1);
  if (!is_simulation_subsystem(out.subsystem)) {
    throw std::invalid_argument(variant + ": not a physics or particles variant");
  }
  if (out.device != "cpu" && out.device != "gpu") {
    throw std::invalid_argument(variant + ": expected device cpu or gpu");
  }
  if (!(spec.budget_fps > 0)) throw std::invalid_argument(variant + ": budget_fps must be positive");
  const double dt = 1.0 / spec.budget_fps;
  if (out.subsystem == "physics") {
    measure_physics(spec, repetition, dt, platform, out);
  } else {
    measure_particles(spec, repetition, dt, platform, out);
  }
  return out;
}

}  // namespace frameplan::measure
