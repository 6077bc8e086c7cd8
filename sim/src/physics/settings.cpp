#include "frameplan/sim/physics/settings.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "frameplan/sim/physics/body.h"

namespace frameplan::sim::physics {
namespace {

void need(std::ostringstream& out, bool ok, const char* what) {
  if (!ok) out << what << '\n';
}

bool finite_non_negative(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

std::string_view to_string(PhysicsLevel level) {
  switch (level) {
    case PhysicsLevel::kOff: return "off";
    case PhysicsLevel::kLow: return "low";
    case PhysicsLevel::kHigh: return "high";
    case PhysicsLevel::kVeryHigh: return "very_high";
  }
  return "off";
}

PhysicsLevel parse_physics_level(std::string_view id) {
  if (id == "off") return PhysicsLevel::kOff;
  if (id == "low") return PhysicsLevel::kLow;
  if (id == "high") return PhysicsLevel::kHigh;
  if (id == "very_high") return PhysicsLevel::kVeryHigh;
  throw std::invalid_argument("physics level '" + std::string(id) +
                              "': expected one of off, low, high, very_high");
}

LevelPlan plan_for(PhysicsLevel level) {
  switch (level) {
    case PhysicsLevel::kOff: return {1, 0, false, false};
    case PhysicsLevel::kLow: return {1, 4, true, false};
    case PhysicsLevel::kHigh: return {1, 12, true, true};
    case PhysicsLevel::kVeryHigh: return {2, 8, true, true};
  }
  return {1, 0, false, false};
}

std::string PhysicsSettings::validate() const {
  std::ostringstream out;
  need(out, std::isfinite(room_size_m) && room_size_m > 0.0, "room_size_m must be finite and positive");
  need(out, is_finite(gravity_mps2), "gravity_mps2 must be finite");
  need(out, threads >= 0, "threads must be >= 0 (0 = OpenMP default)");
  need(out, finite_non_negative(linear_slop_m), "linear_slop_m must be finite and >= 0");
  need(out, std::isfinite(position_correction) && position_correction >= 0.0 && position_correction <= 1.0,
       "position_correction must be in [0, 1]");
  need(out, finite_non_negative(bounce_threshold_mps), "bounce_threshold_mps must be finite and >= 0");
  need(out, finite_non_negative(static_friction_speed_mps), "static_friction_speed_mps must be finite and >= 0");
  need(out, is_finite(viewer), "viewer must be finite");
  need(out, finite_non_negative(lod_distance_m), "lod_distance_m must be finite and >= 0 (0 = off)");
  need(out, std::isfinite(far_iteration_fraction) && far_iteration_fraction > 0.0 && far_iteration_fraction <= 1.0,
       "far_iteration_fraction must be in (0, 1]");
  return out.str();
}

void PhysicsSettings::check() const {
  const std::string problems = validate();
  if (!problems.empty()) throw std::invalid_argument("physics settings: " + problems);
}

std::string BodyDesc::validate() const {
  std::ostringstream out;
  if (shape == Shape::kSphere) {
    need(out, std::isfinite(radius_m) && radius_m > 0.0, "radius_m must be finite and positive");
  } else {
    need(out, is_finite(half_extents_m) && half_extents_m.x > 0.0 && half_extents_m.y > 0.0 && half_extents_m.z > 0.0,
         "half_extents_m must be finite and positive");
  }
  need(out, finite_non_negative(mass_kg), "mass_kg must be finite and >= 0 (0 = static)");
  need(out, is_finite(position_m), "position_m must be finite");
  need(out, orientation.is_finite() &&
                (orientation.w * orientation.w + orientation.x * orientation.x +
                 orientation.y * orientation.y + orientation.z * orientation.z) > 1e-12,
       "orientation must be a finite, non-zero quaternion");
  need(out, is_finite(velocity_mps), "velocity_mps must be finite");
  need(out, is_finite(angular_velocity_radps), "angular_velocity_radps must be finite");
  need(out, finite_non_negative(material.static_friction), "material.static_friction must be finite and >= 0");
  need(out, finite_non_negative(material.kinetic_friction), "material.kinetic_friction must be finite and >= 0");
  need(out, std::isfinite(material.restitution) && material.restitution >= 0.0 && material.restitution <= 1.0,
       "material.restitution must be in [0, 1]");
  return out.str();
}

}  // namespace frameplan::sim::physics
