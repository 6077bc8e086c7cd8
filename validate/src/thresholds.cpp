#include "frameplan/validate/thresholds.h"

#include <map>

namespace frameplan::validate {
namespace {

struct Claim {
  const char* variant;
  const char* quantity;
  int thesis;
  const char* source;
};

constexpr Claim kClaims[] = {
    {"shading.high", "lights", 14, "C7, T4.4: High used up to 14 lights"},
    {"shading.very_high", "lights", 7, "C7, T4.4: Very High below 8 lights"},
    {"illumination.high", "lights", 50, "C8, T4.6: High used up to 50 lights"},
    {"reflection.high", "lights", 7, "C9, T4.8: High for 7 lights or fewer"},
    {"post.high", "lights", 15, "C12, T4.13: High for fewer than 15 lights"},
    {"physics.cpu.high", "objects", 125, "T4.9: High for 1-125 objects"},
    {"physics.gpu.high", "objects", 125, "T4.9: High for 1-125 objects"},
    {"particles.cpu.high", "particles", 7500, "C11, T4.11: High for 1500-7500 particles"},
    {"particles.gpu.high", "particles", 7500, "C11, T4.11: High for 1500-7500 particles"},
};

}  // namespace

std::vector<CountThreshold> count_thresholds(const Measurements& m) {
  std::vector<CountThreshold> out;
  for (const Claim& c : kClaims) {
    CountThreshold t;
    t.variant = c.variant;
    t.quantity = c.quantity;
    t.thesis = c.thesis;
    t.source = c.source;
    // (count, frame ms, budget ms) of the variant, in its subsystem's reference scene.
    std::map<int, std::pair<double, double>> points;
    if (t.quantity == "lights") {
      const ReferenceScene& ref = m.reference_of(t.variant);
      for (const MeasuredPoint& p : m.points()) {
        if (p.variant != t.variant || p.light_kind() != LightKind::kDynamic || p.mesh != ref.mesh ||
            p.width != ref.width || p.height != ref.height) {
          continue;
        }
        points[p.lights()] = {p.frame_ms, 1000.0 / p.budget_fps};
        m.read(p);
      }
    } else {
      for (const MeasuredPoint& p : m.by_quantity(t.variant, t.quantity)) {
        const int q = t.quantity == "objects" ? p.objects : p.particles;
        points[q] = {p.frame_ms, 1000.0 / p.budget_fps};
      }
    }
    if (!points.empty()) {
      t.here = 0;
      bool all_within = true;
      for (const auto& [count, v] : points) {
        t.fps.emplace_back(count, 1000.0 / v.first);
        all_within = all_within && v.first <= v.second;
        if (all_within) t.here = count;
      }
    }
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace frameplan::validate
