#include "frameplan/sim/particles/settings.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace frameplan::sim::particles {
namespace {

void need(std::ostringstream& out, bool ok, const char* what) {
  if (!ok) out << what << '\n';
}
bool finite_non_negative(double v) { return std::isfinite(v) && v >= 0.0; }
bool finite_non_negative(const Vec3& v) {
  return finite_non_negative(v.x) && finite_non_negative(v.y) && finite_non_negative(v.z);
}

}  // namespace

std::string_view to_string(ParticleLevel level) {
  switch (level) {
    case ParticleLevel::kLow: return "low";
    case ParticleLevel::kMedium: return "medium";
    case ParticleLevel::kHigh: return "high";
    case ParticleLevel::kVeryHigh: return "very_high";
  }
  return "low";
}

ParticleLevel parse_particle_level(std::string_view id) {
  if (id == "low") return ParticleLevel::kLow;
  if (id == "medium") return ParticleLevel::kMedium;
  if (id == "high") return ParticleLevel::kHigh;
  if (id == "very_high") return ParticleLevel::kVeryHigh;
  throw std::invalid_argument("particle level '" + std::string(id) +
                              "': expected one of low, medium, high, very_high");
}

double reduction(ParticleLevel level) {
  switch (level) {
    case ParticleLevel::kLow: return 0.75;
    case ParticleLevel::kMedium: return 0.5;
    case ParticleLevel::kHigh: return 0.25;
    case ParticleLevel::kVeryHigh: return 0.0;
  }
  return 0.0;
}

QualityScale quality_scale(ParticleLevel level, double alpha) {
  QualityScale q;
  q.count = 1.0 - reduction(level);
  const double wanted_alpha = alpha / std::sqrt(q.count);
  const double new_alpha = std::min(1.0, wanted_alpha);
  q.alpha = alpha > 0.0 ? new_alpha / alpha : 1.0;
  // count * size^2 * alpha constant.
  q.size = 1.0 / std::sqrt(q.count * q.alpha);
  return q;
}

std::string EmitterSettings::validate() const {
  std::ostringstream out;
  need(out, is_finite(position_m), "position_m must be finite");
  need(out, is_finite(emitter_velocity_mps), "emitter_velocity_mps must be finite");
  need(out, finite_non_negative(spawn_half_extents_m), "spawn_half_extents_m must be finite and >= 0");
  need(out, finite_non_negative(rate_per_s), "rate_per_s must be finite and >= 0");
  need(out, burst >= 0, "burst must be >= 0");
  need(out, finite_non_negative(time_to_live_min_s), "time_to_live_min_s must be finite and >= 0");
  need(out, finite_non_negative(time_to_live_max_s), "time_to_live_max_s must be finite and >= 0");
  need(out, !(time_to_live_max_s < time_to_live_min_s), "time_to_live_max_s must be >= time_to_live_min_s");
  need(out, is_finite(velocity.mean_mps), "velocity.mean_mps must be finite");
  need(out, finite_non_negative(velocity.spread_mps), "velocity.spread_mps must be finite and >= 0");
  need(out, finite_non_negative(velocity.speed_min_mps), "velocity.speed_min_mps must be finite and >= 0");
  need(out, finite_non_negative(velocity.speed_max_mps), "velocity.speed_max_mps must be finite and >= 0");
  need(out, !(velocity.speed_max_mps < velocity.speed_min_mps), "velocity.speed_max_mps must be >= speed_min_mps");
  need(out, is_finite(acceleration_mps2), "acceleration_mps2 must be finite");
  need(out, std::isfinite(size_m) && size_m > 0.0, "size_m must be finite and positive");
  need(out, std::isfinite(alpha) && alpha > 0.0 && alpha <= 1.0, "alpha must be in (0, 1]");
  need(out, std::all_of(color, color + 3, [](float c) { return std::isfinite(c) && c >= 0.0f && c <= 1.0f; }),
       "color components must be in [0, 1]");
  need(out, max_particles >= 0, "max_particles must be >= 0");
  need(out, std::isfinite(restitution) && restitution >= 0.0 && restitution <= 1.0, "restitution must be in [0, 1]");
  return out.str();
}

std::string ParticleSettings::validate() const {
  std::ostringstream out;
  need(out, std::isfinite(room_size_m) && room_size_m > 0.0, "room_size_m must be finite and positive");
  need(out, threads >= 0, "threads must be >= 0 (0 = OpenMP default)");
  return out.str();
}

void ParticleSettings::check() const {
  const std::string problems = validate();
  if (!problems.empty()) throw std::invalid_argument("particle settings: " + problems);
}

EmitterSettings steady_emitter(int count) {
  EmitterSettings e;
  e.name = "sweep";
  e.rate_per_s = 0;
  e.burst = count;
  e.max_particles = count;
  e.time_to_live_min_s = e.time_to_live_max_s = 1e9;
  e.velocity.kind = VelocityKind::kSphere;
  e.velocity.speed_min_mps = 1;
  e.velocity.speed_max_mps = 5;
  e.collide_with_room = true;
  return e;
}

}  // namespace frameplan::sim::particles
