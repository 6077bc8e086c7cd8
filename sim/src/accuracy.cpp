#include "frameplan/sim/accuracy.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "frameplan/sim/particles/particle_system.h"
#include "frameplan/sim/physics/world.h"

namespace frameplan::sim {
namespace {

using Clock = std::chrono::steady_clock;

std::uint64_t steps_for(double duration, double dt) {
  return static_cast<std::uint64_t>(std::llround(duration / dt));
}

void check_time(double dt, double duration, const char* who) {
  std::ostringstream out;
  if (!(std::isfinite(dt) && dt > 0)) out << "dt_s must be finite and positive\n";
  if (!(std::isfinite(duration) && duration > 0)) out << "duration_s must be finite and positive\n";
  if (out.str().empty() && steps_for(duration, dt) > 10000000) out << "duration_s / dt_s exceeds 1e7 steps\n";
  if (!out.str().empty()) throw std::invalid_argument(std::string(who) + ": " + out.str());
}

}  // namespace

particles::EmitterSettings default_accuracy_fountain() {
  particles::EmitterSettings e;
  e.name = "accuracy_fountain";
  e.position_m = {0, -40, 0};
  e.spawn_half_extents_m = {0.5, 0.1, 0.5};
  e.rate_per_s = 3000;
  e.burst = 0;
  e.time_to_live_min_s = 1.5;
  e.time_to_live_max_s = 2.5;
  e.velocity.kind = particles::VelocityKind::kBox;
  e.velocity.mean_mps = {0, 12, 0};
  e.velocity.spread_mps = {3, 2, 3};
  e.acceleration_mps2 = {0, -9.81, 0};
  e.size_m = 0.1;
  e.alpha = 0.5;
  e.max_particles = 9000;
  return e;
}

std::string_view to_string(PhysicsAccuracyScene scene) {
  return scene == PhysicsAccuracyScene::kBoxRoom ? "box_room" : "sphere_room";
}

PhysicsAccuracyScene parse_physics_accuracy_scene(std::string_view id) {
  if (id == "sphere_room") return PhysicsAccuracyScene::kSphereRoom;
  if (id == "box_room") return PhysicsAccuracyScene::kBoxRoom;
  throw std::invalid_argument("physics accuracy scene \"" + std::string(id) + "\": expected sphere_room or box_room");
}

void PhysicsAccuracyOptions::check() const {
  if (which == PhysicsAccuracyScene::kBoxRoom) {
    box_scene.check();
  } else if (which == PhysicsAccuracyScene::kSphereRoom) {
    scene.check();
  } else {
    throw std::invalid_argument("physics accuracy: unknown scene");
  }
  check_time(dt_s, duration_s, "physics accuracy");
  if (threads < 0) throw std::invalid_argument("physics accuracy: threads must be >= 0");
}

std::vector<physics::BodyDesc> PhysicsAccuracyOptions::bodies() const {
  return which == PhysicsAccuracyScene::kBoxRoom ? physics::box_room_bodies(box_scene)
                                                 : physics::sphere_room_bodies(scene);
}

double PhysicsAccuracyOptions::room_size_m() const {
  return which == PhysicsAccuracyScene::kBoxRoom ? box_scene.room.room_size_m : scene.room_size_m;
}

PhysicsAccuracyOptions box_room_accuracy_options() {
  PhysicsAccuracyOptions o;
  o.which = PhysicsAccuracyScene::kBoxRoom;
  return o;
}

PhysicsState physics_state(const physics::World& world, const std::vector<physics::BodyDesc>& bodies) {
  PhysicsState s;
  const std::size_t n = world.body_count();
  if (bodies.size() != n) {
    throw std::invalid_argument("physics accuracy: the world has " + std::to_string(n) + " bodies, the list " +
                                std::to_string(bodies.size()));
  }
  s.positions_m.reserve(n);
  s.velocities_mps.reserve(n);
  s.orientations.reserve(n);
  s.is_box.reserve(n);
  for (physics::BodyId i = 0; i < n; ++i) {
    s.positions_m.push_back(world.position(i));
    s.velocities_mps.push_back(world.velocity(i));
    s.orientations.push_back(world.orientation(i));
    s.is_box.push_back(bodies[i].shape == physics::Shape::kBox);
  }
  return s;
}

namespace {

physics::World make_world(const PhysicsAccuracyOptions& o, const std::vector<physics::BodyDesc>& bodies,
                          physics::PhysicsSettings s) {
  s.room_size_m = o.room_size_m();
  physics::World w(s);
  for (const physics::BodyDesc& b : bodies) w.add_body(b);
  return w;
}

}  // namespace

PhysicsState physics_reference(const PhysicsAccuracyOptions& o) {
  o.check();
  physics::PhysicsSettings s;
  s.threads = o.threads;
  s.level = physics::PhysicsLevel::kVeryHigh;
  const std::vector<physics::BodyDesc> bodies = o.bodies();
  physics::World reference = make_world(o, bodies, s);
  const double fine_dt = o.dt_s / 16.0;
  const std::uint64_t steps = steps_for(o.duration_s, o.dt_s);
  for (std::uint64_t k = 0; k < steps * 16; ++k) reference.step(fine_dt);
  return physics_state(reference, bodies);
}

double orientation_angle_rad(const Quat& a, const Quat& b) {
  // For unit quaternions on the same side (a.b >= 0; q and -q are one rotation), |a - b| =
  // 2 sin(angle / 4) and |a + b| = 2 cos(angle / 4): accurate for small angles, and exactly 0
  // for equal orientations.
  const double s = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z < 0 ? -1.0 : 1.0;
  const double dw = a.w - s * b.w, dx = a.x - s * b.x, dy = a.y - s * b.y, dz = a.z - s * b.z;
  const double pw = a.w + s * b.w, px = a.x + s * b.x, py = a.y + s * b.y, pz = a.z + s * b.z;
  return 4.0 * std::atan2(std::sqrt(dw * dw + dx * dx + dy * dy + dz * dz),
                          std::sqrt(pw * pw + px * px + py * py + pz * pz));
}

AccuracyRow physics_error(const PhysicsState& run, const PhysicsState& reference) {
  const std::size_t n = reference.positions_m.size();
  if (run.positions_m.size() != n || run.velocities_mps.size() != n || run.orientations.size() != n ||
      reference.velocities_mps.size() != n || reference.orientations.size() != n || reference.is_box.size() != n) {
    throw std::invalid_argument("physics accuracy: the run has " + std::to_string(run.positions_m.size()) +
                                " bodies, the reference " + std::to_string(n));
  }
  double sp = 0, sv = 0, sa = 0;
  std::size_t boxes = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 dp = run.positions_m[i] - reference.positions_m[i];
    const Vec3 dv = run.velocities_mps[i] - reference.velocities_mps[i];
    sp += dot(dp, dp);
    sv += dot(dv, dv);
    if (reference.is_box[i]) {
      const double a = orientation_angle_rad(run.orientations[i], reference.orientations[i]);
      sa += a * a;
      ++boxes;
    }
  }
  AccuracyRow r;
  r.position_error_m = n ? std::sqrt(sp / static_cast<double>(n)) : 0.0;
  r.velocity_error_mps = n ? std::sqrt(sv / static_cast<double>(n)) : 0.0;
  if (boxes > 0) r.orientation_error_rad = std::sqrt(sa / static_cast<double>(boxes));
  r.error = r.position_error_m;
  return r;
}

void ParticleAccuracyOptions::check() const {
  check_time(dt_s, duration_s, "particle accuracy");
  if (threads < 0) throw std::invalid_argument("particle accuracy: threads must be >= 0");
  if (!use_default_emitter) {
    const std::string p = emitter.validate();
    if (!p.empty()) throw std::invalid_argument("particle accuracy: emitter: " + p);
    if (emitter.collide_with_room) {
      throw std::invalid_argument("particle accuracy: the closed form needs collide_with_room = false");
    }
  }
}

std::vector<AccuracyRow> physics_accuracy(const PhysicsAccuracyOptions& o, const PhysicsState* given) {
  o.check();
  using physics::PhysicsLevel;
  const std::uint64_t steps = steps_for(o.duration_s, o.dt_s);
  const PhysicsState reference = given ? *given : physics_reference(o);
  const std::vector<physics::BodyDesc> bodies = o.bodies();

  std::vector<AccuracyRow> rows;
  for (PhysicsLevel level : {PhysicsLevel::kOff, PhysicsLevel::kLow, PhysicsLevel::kHigh, PhysicsLevel::kVeryHigh}) {
    physics::PhysicsSettings s;
    s.threads = o.threads;
    s.level = level;
    physics::World w = make_world(o, bodies, s);
    const auto t0 = Clock::now();
    for (std::uint64_t k = 0; k < steps; ++k) w.step(o.dt_s);
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    AccuracyRow r = physics_error(physics_state(w, bodies), reference);
    r.level = std::string(physics::to_string(level));
    r.time_per_step_s = steps ? seconds / static_cast<double>(steps) : 0.0;
    r.steps = steps;
    r.error_measure = "RMS position error (m) against very_high at dt/16";
    r.scene = std::string(to_string(o.which));
    rows.push_back(r);
  }
  return rows;
}

std::vector<AccuracyRow> particles_accuracy(const ParticleAccuracyOptions& o) {
  o.check();
  using particles::ParticleLevel;
  const particles::EmitterSettings e = o.use_default_emitter ? default_accuracy_fountain() : o.emitter;
  const std::uint64_t steps = steps_for(o.duration_s, o.dt_s);
  constexpr int kGrid = 8;

  struct Field {
    std::vector<double> cells = std::vector<double>(kGrid * kGrid * kGrid, 0.0);
    double total = 0.0;
  };
  struct Run {
    std::vector<Vec3> closed_form;  // per live particle, double precision
    std::vector<Vec3> simulated;
    std::vector<Vec3> closed_velocity, simulated_velocity;
    double weight = 0.0;  // size^2 alpha of one particle
    double seconds = 0.0;
  };
  auto run = [&](ParticleLevel level, std::uint64_t seed) {
    particles::ParticleSettings s;
    s.level = level;
    s.threads = o.threads;
    s.seed = seed;
    s.record_spawns = true;
    particles::ParticleSystem sys(s);
    sys.add_emitter(e);
    const auto t0 = Clock::now();
    for (std::uint64_t k = 0; k < steps; ++k) sys.step(o.dt_s);
    Run r;
    r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    std::unordered_map<std::uint32_t, const particles::SpawnRecord*> by_id;
    for (const auto& rec : sys.spawns()) by_id[rec.id] = &rec;
    const particles::ParticlePool& p = sys.pool(0);
    r.weight = static_cast<double>(p.size_m) * p.size_m * p.alpha;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const particles::SpawnRecord& rec = *by_id.at(p.id[i]);
      const double t = sys.time_s() - rec.time_s;
      r.closed_form.push_back(rec.position_m + rec.velocity_mps * t + rec.acceleration_mps2 * (0.5 * t * t));
      r.closed_velocity.push_back(rec.velocity_mps + rec.acceleration_mps2 * t);
      r.simulated.push_back({p.px[i], p.py[i], p.pz[i]});
      r.simulated_velocity.push_back({p.vx[i], p.vy[i], p.vz[i]});
    }
    return r;
  };

  // The reference is an independent very_high draw (another seed), so the very_high row shows
  // the sampling-noise floor of the measure rather than a trivial zero.
  const Run reference = run(ParticleLevel::kVeryHigh, o.seed + 0x9E3779B9ull);
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& q : reference.closed_form) {
    for (int a = 0; a < 3; ++a) { lo[a] = std::min(lo[a], q[a]); hi[a] = std::max(hi[a], q[a]); }
  }
  auto field = [&](const std::vector<Vec3>& pts, double weight) {
    Field f;
    for (const Vec3& q : pts) {
      int c[3];
      for (int a = 0; a < 3; ++a) {
        const double span = hi[a] - lo[a];
        const double u = span > 0 ? (q[a] - lo[a]) / span : 0.0;
        c[a] = std::clamp(static_cast<int>(u * kGrid), 0, kGrid - 1);
      }
      f.cells[static_cast<std::size_t>((c[0] * kGrid + c[1]) * kGrid + c[2])] += weight;
      f.total += weight;
    }
    return f;
  };
  const Field ref_field = field(reference.closed_form, reference.weight);

  std::vector<AccuracyRow> rows;
  for (ParticleLevel level : {ParticleLevel::kLow, ParticleLevel::kMedium, ParticleLevel::kHigh, ParticleLevel::kVeryHigh}) {
    const Run r = run(level, o.seed);
    const Field f = field(r.simulated, r.weight);
    double l1 = 0;
    for (std::size_t k = 0; k < f.cells.size(); ++k) l1 += std::fabs(f.cells[k] - ref_field.cells[k]);
    double pe = 0, ve = 0;
    for (std::size_t i = 0; i < r.simulated.size(); ++i) {
      pe = std::max(pe, length(r.simulated[i] - r.closed_form[i]));
      ve = std::max(ve, length(r.simulated_velocity[i] - r.closed_velocity[i]));
    }
    AccuracyRow row;
    row.level = std::string(particles::to_string(level));
    row.error = ref_field.total > 0 ? l1 / ref_field.total : 0.0;
    row.position_error_m = pe;
    row.velocity_error_mps = ve;
    row.time_per_step_s = steps ? r.seconds / static_cast<double>(steps) : 0.0;
    row.steps = steps;
    row.error_measure = "coverage L1 error against the very_high closed form (fraction)";
    row.scene = e.name;
    rows.push_back(row);
  }
  return rows;
}

}  // namespace frameplan::sim
