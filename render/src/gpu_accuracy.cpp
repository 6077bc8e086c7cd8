#include "frameplan/render/gpu_accuracy.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <unordered_map>

#include "frameplan/render/particles/gpu_particles.h"
#include "frameplan/render/physics/gpu_world.h"
#include "frameplan/render/platform.h"
#include "frameplan/sim/particles/particle_system.h"
#include "frameplan/sim/physics/world.h"

namespace frameplan::render {
namespace {

using Clock = std::chrono::steady_clock;
namespace sph = sim::physics;
namespace sp = sim::particles;

std::uint64_t steps_for(double duration, double dt) {
  return static_cast<std::uint64_t>(std::llround(duration / dt));
}

}  // namespace

std::vector<sim::AccuracyRow> gpu_physics_accuracy(Platform& platform, const sim::PhysicsAccuracyOptions& o) {
  o.check();
  const std::uint64_t steps = steps_for(o.duration_s, o.dt_s);
  sph::PhysicsSettings base;
  base.threads = o.threads;
  base.level = sph::PhysicsLevel::kVeryHigh;
  sph::World reference = sph::make_sphere_room(o.scene, base);
  for (std::uint64_t k = 0; k < steps * 16; ++k) reference.step(o.dt_s / 16.0);
  base.room_size_m = o.scene.room_size_m;
  const std::vector<sph::BodyDesc> bodies = sph::sphere_room_bodies(o.scene);

  std::vector<sim::AccuracyRow> rows;
  for (auto level : {sph::PhysicsLevel::kOff, sph::PhysicsLevel::kLow, sph::PhysicsLevel::kHigh,
                     sph::PhysicsLevel::kVeryHigh}) {
    sph::PhysicsSettings s = base;
    s.level = level;
    physics::GpuWorld w(platform, s, bodies);
    w.finish();
    const auto t0 = Clock::now();
    for (std::uint64_t k = 0; k < steps; ++k) w.step(o.dt_s);
    w.finish();
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const auto p = w.positions(), v = w.velocities();
    double ep = 0, ev = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const sim::Vec3 dp = p[i] - reference.position(static_cast<sph::BodyId>(i));
      const sim::Vec3 dv = v[i] - reference.velocity(static_cast<sph::BodyId>(i));
      ep += dot(dp, dp);
      ev += dot(dv, dv);
    }
    sim::AccuracyRow r;
    r.level = std::string(sph::to_string(level));
    const double n = static_cast<double>(p.size());
    r.position_error_m = p.empty() ? 0.0 : std::sqrt(ep / n);
    r.velocity_error_mps = p.empty() ? 0.0 : std::sqrt(ev / n);
    r.error = r.position_error_m;
    r.time_per_step_s = steps ? seconds / static_cast<double>(steps) : 0.0;
    r.steps = steps;
    r.error_measure = "RMS position error (m) against the CPU very_high at dt/16";
    rows.push_back(r);
  }
  return rows;
}

std::vector<sim::AccuracyRow> gpu_particles_accuracy(Platform& platform, const sim::ParticleAccuracyOptions& o) {
  o.check();
  const sp::EmitterSettings e = o.use_default_emitter ? sim::default_accuracy_fountain() : o.emitter;
  const std::uint64_t steps = steps_for(o.duration_s, o.dt_s);
  std::vector<sim::AccuracyRow> rows;
  for (auto level : {sp::ParticleLevel::kLow, sp::ParticleLevel::kMedium, sp::ParticleLevel::kHigh,
                     sp::ParticleLevel::kVeryHigh}) {
    sp::ParticleSettings s;
    s.level = level;
    s.threads = o.threads;
    s.seed = o.seed;
    s.record_spawns = true;
    sp::ParticleSystem cpu(s);  // the spawn records (same seed, same particles)
    cpu.add_emitter(e);
    particles::GpuParticleSystem gpu(platform, s);
    gpu.add_emitter(e);
    double seconds = 0;
    for (std::uint64_t k = 0; k < steps; ++k) {
      cpu.step(o.dt_s);
      const auto t0 = Clock::now();
      gpu.step(o.dt_s);  // synchronous: reads the live counters back
      seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    }
    std::unordered_map<std::uint32_t, const sp::SpawnRecord*> by_id;
    for (const auto& rec : cpu.spawns()) by_id[rec.id] = &rec;
    sp::ParticlePool p;
    gpu.read_back(0, &p);
    double pe = 0, ve = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const sp::SpawnRecord& rec = *by_id.at(p.id[i]);
      const double t = gpu.time_s() - rec.time_s;
      const sim::Vec3 cp = rec.position_m + rec.velocity_mps * t + rec.acceleration_mps2 * (0.5 * t * t);
      const sim::Vec3 cv = rec.velocity_mps + rec.acceleration_mps2 * t;
      pe = std::max(pe, length(sim::Vec3{p.px[i], p.py[i], p.pz[i]} - cp));
      ve = std::max(ve, length(sim::Vec3{p.vx[i], p.vy[i], p.vz[i]} - cv));
    }
    sim::AccuracyRow r;
    r.level = std::string(sp::to_string(level));
    r.error = pe;
    r.position_error_m = pe;
    r.velocity_error_mps = ve;
    r.time_per_step_s = steps ? seconds / static_cast<double>(steps) : 0.0;
    r.steps = steps;
    r.error_measure = "largest position error (m) of a live particle against its closed form";
    rows.push_back(r);
  }
  return rows;
}

}  // namespace frameplan::render
