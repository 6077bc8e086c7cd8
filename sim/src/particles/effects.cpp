#include "frameplan/sim/particles/effects.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace frameplan::sim::particles {
namespace {

using nlohmann::json;

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw EffectError(source_ + ": " + (path.empty() ? "/" : path) + ": " + what);
  }

  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "expected a number, got " + j.dump());
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "expected a finite number");
    return v;
  }
  double non_negative(const json& j, const std::string& path) const {
    const double v = number(j, path);
    if (v < 0) fail(path, "expected a number >= 0, got " + j.dump());
    return v;
  }
  int count(const json& j, const std::string& path) const {
    if (!j.is_number_integer() || j.get<long long>() < 0 || j.get<long long>() > 100000000) {
      fail(path, "expected an integer in [0, 100000000], got " + j.dump());
    }
    return static_cast<int>(j.get<long long>());
  }
  Vec3 vec3(const json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 3) fail(path, "expected an array of 3 numbers, got " + j.dump());
    return {number(j[0], path + "/0"), number(j[1], path + "/1"), number(j[2], path + "/2")};
  }
  std::pair<double, double> range(const json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 2) fail(path, "expected [min, max], got " + j.dump());
    const double lo = non_negative(j[0], path + "/0"), hi = non_negative(j[1], path + "/1");
    if (hi < lo) fail(path, "expected min <= max, got " + j.dump());
    return {lo, hi};
  }
  std::string string(const json& j, const std::string& path) const {
    if (!j.is_string()) fail(path, "expected a string, got " + j.dump());
    return j.get<std::string>();
  }
  bool boolean(const json& j, const std::string& path) const {
    if (!j.is_boolean()) fail(path, "expected true or false, got " + j.dump());
    return j.get<bool>();
  }
  void object(const json& j, const std::string& path) const {
    if (!j.is_object()) fail(path, "expected an object, got " + j.dump());
  }

  VelocityDistribution velocity(const json& j, const std::string& path) const {
    object(j, path);
    VelocityDistribution v;
    std::string kind = "box";
    if (j.contains("kind")) kind = string(j["kind"], path + "/kind");
    if (kind == "box") {
      v.kind = VelocityKind::kBox;
    } else if (kind == "sphere") {
      v.kind = VelocityKind::kSphere;
    } else {
      fail(path + "/kind", "expected \"box\" or \"sphere\", got \"" + kind + "\"");
    }
    for (const auto& [key, value] : j.items()) {
      const std::string p = path + "/" + key;
      if (key == "kind") continue;
      if (key == "mean") {
        v.mean_mps = vec3(value, p);
      } else if (key == "spread" && v.kind == VelocityKind::kBox) {
        v.spread_mps = vec3(value, p);
        if (v.spread_mps.x < 0 || v.spread_mps.y < 0 || v.spread_mps.z < 0) fail(p, "expected components >= 0");
      } else if (key == "speed" && v.kind == VelocityKind::kSphere) {
        std::tie(v.speed_min_mps, v.speed_max_mps) = range(value, p);
      } else {
        fail(p, "unknown key for velocity kind \"" + kind + "\" (expected mean, " +
                    (v.kind == VelocityKind::kBox ? "spread)" : "speed)"));
      }
    }
    return v;
  }

  EmitterSettings emitter(const json& j, const std::string& path) const {
    object(j, path);
    EmitterSettings e;
    for (const auto& [key, value] : j.items()) {
      const std::string p = path + "/" + key;
      if (key == "name") e.name = string(value, p);
      else if (key == "position") e.position_m = vec3(value, p);
      else if (key == "emitter_velocity") e.emitter_velocity_mps = vec3(value, p);
      else if (key == "spawn_half_extents") {
        e.spawn_half_extents_m = vec3(value, p);
        if (e.spawn_half_extents_m.x < 0 || e.spawn_half_extents_m.y < 0 || e.spawn_half_extents_m.z < 0) {
          fail(p, "expected components >= 0");
        }
      } else if (key == "rate_per_s") e.rate_per_s = non_negative(value, p);
      else if (key == "burst") e.burst = count(value, p);
      else if (key == "time_to_live_s") std::tie(e.time_to_live_min_s, e.time_to_live_max_s) = range(value, p);
      else if (key == "velocity") e.velocity = velocity(value, p);
      else if (key == "acceleration") e.acceleration_mps2 = vec3(value, p);
      else if (key == "size_m") {
        e.size_m = number(value, p);
        if (!(e.size_m > 0)) fail(p, "expected a number > 0, got " + value.dump());
      } else if (key == "alpha") {
        e.alpha = number(value, p);
        if (!(e.alpha > 0 && e.alpha <= 1)) fail(p, "expected a number in (0, 1], got " + value.dump());
      } else if (key == "color") {
        const Vec3 c = vec3(value, p);
        for (int k = 0; k < 3; ++k) {
          if (c[k] < 0 || c[k] > 1) fail(p + "/" + std::to_string(k), "expected a number in [0, 1]");
          e.color[k] = static_cast<float>(c[k]);
        }
      } else if (key == "max_particles") e.max_particles = count(value, p);
      else if (key == "collide_with_room") e.collide_with_room = boolean(value, p);
      else if (key == "restitution") {
        e.restitution = number(value, p);
        if (e.restitution < 0 || e.restitution > 1) fail(p, "expected a number in [0, 1], got " + value.dump());
      } else {
        fail(p, "unknown key (expected name, position, emitter_velocity, spawn_half_extents, rate_per_s, "
                "burst, time_to_live_s, velocity, acceleration, size_m, alpha, color, max_particles, "
                "collide_with_room, restitution)");
      }
    }
    const std::string problems = e.validate();
    if (!problems.empty()) fail(path, problems);
    return e;
  }

  EffectPreset preset(const json& j) const {
    object(j, "");
    EffectPreset out;
    if (!j.contains("emitters")) fail("", "missing key \"emitters\"");
    for (const auto& [key, value] : j.items()) {
      const std::string p = "/" + key;
      if (key == "name") out.name = string(value, p);
      else if (key == "description") out.description = string(value, p);
      else if (key == "emitters") {
        if (!value.is_array() || value.empty()) fail(p, "expected a non-empty array of emitters");
        for (std::size_t k = 0; k < value.size(); ++k) out.emitters.push_back(emitter(value[k], p + "/" + std::to_string(k)));
      } else {
        fail(p, "unknown key (expected name, description, emitters)");
      }
    }
    return out;
  }

 private:
  std::string source_;
};

}  // namespace

EffectPreset parse_effect_preset(std::string_view text, const std::string& source) {
  json j;
  try {
    j = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    // Byte offset to line and column.
    std::size_t line = 1, column = 1;
    for (std::size_t k = 0; k + 1 < e.byte && k < text.size(); ++k) {
      if (text[k] == '\n') { ++line; column = 1; } else { ++column; }
    }
    throw EffectError(source + ":" + std::to_string(line) + ":" + std::to_string(column) +
                      ": invalid JSON: " + e.what());
  }
  return Reader(source).preset(j);
}

EffectPreset read_effect_preset(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw EffectError(path + ": cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_effect_preset(text.str(), path);
}

const std::vector<std::string>& effect_preset_names() {
  static const std::vector<std::string> names = {"explosion", "fire", "smoke", "dust", "sparks", "tread_marks", "beams"};
  return names;
}

}  // namespace frameplan::sim::particles
