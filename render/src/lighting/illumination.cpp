#include "frameplan/render/lighting/illumination.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

namespace frameplan::render {

void IlluminationSettings::validate() const {
  if (low_max_lights < 1 || low_max_lights > 1024) {
    throw std::invalid_argument("illumination settings: low_max_lights must be in [1, 1024], got " +
                                std::to_string(low_max_lights));
  }
  if (max_occluders < 0 || max_occluders > 4096) {
    throw std::invalid_argument("illumination settings: max_occluders must be in [0, 4096], got " +
                                std::to_string(max_occluders));
  }
  if (!(occluder_scale > 0 && occluder_scale <= 2)) {
    throw std::invalid_argument("illumination settings: occluder_scale must be in (0, 2]");
  }
}

float light_importance(const PointLight& light, glm::vec3 focus) {
  const float luminance = 0.2126f * light.color.r + 0.7152f * light.color.g + 0.0722f * light.color.b;
  const float q = glm::length(light.position - focus) / light.range;
  return luminance / (1.0f + q * q);
}

int select_important_lights(std::span<const PointLight> lights, glm::vec3 focus, int max_lights,
                            std::span<int> out) {
  const int capacity = std::min<int>(std::max(max_lights, 0), static_cast<int>(out.size()));
  int count = 0;
  for (int i = 0; i < static_cast<int>(lights.size()); ++i) {
    const float importance = light_importance(lights[static_cast<std::size_t>(i)], focus);
    // Position among the kept ones (strictly more important first; ties keep the lower index).
    int at = count;
    while (at > 0 && light_importance(lights[static_cast<std::size_t>(out[static_cast<std::size_t>(at - 1)])],
                                      focus) < importance) {
      --at;
    }
    if (at >= capacity) continue;
    const int last = std::min(count, capacity - 1);
    for (int k = last; k > at; --k) out[static_cast<std::size_t>(k)] = out[static_cast<std::size_t>(k - 1)];
    out[static_cast<std::size_t>(at)] = i;
    if (count < capacity) ++count;
  }
  return count;
}

}  // namespace frameplan::render
