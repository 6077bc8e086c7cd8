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

std::vector<sim::AccuracyRow> gpu_physics_accuracy(Platform& platform, const sim::PhysicsAccuracyOptions& o,
                                                   const sim::PhysicsState* given) {
  o.check();
  const std::uint64_t steps = steps_for(o.duration_s, o.dt_s);
  const sim::PhysicsState reference = given ? *given : sim::physics_reference(o);
  const std::vector<sph::BodyDesc> bodies = o.bodies();
  sph::PhysicsSettings base;
  base.threads = o.threads;
  base.room_size_m = o.room_size_m();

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
    sim::PhysicsState state;
    state.positions_m = w.positions();
    state.velocities_mps = w.velocities();
    state.orientations = w.orientations();
    for (const sph::BodyDesc& b : bodies) state.is_box.push_back(b.shape == sph::Shape::kBox);
    sim::AccuracyRow r = sim::physics_error(state, reference);
    r.level = std::string(sph::to_string(level));
    r.time_per_step_s = steps ? seconds / static_cast<double>(steps) : 0.0;
    r.steps = steps;
    r.error_measure = "RMS position error (m) against the CPU very_high at dt/16";
    r.scene = std::string(sim::to_string(o.which));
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
    r.scene = e.name;
    rows.push_back(r);
  }
  return rows;
}

}  // namespace frameplan::render
