#include "frameplan/validate/crossovers.h"

#include "frameplan/model/composition.h"
#include "frameplan/scene/catalog.h"

namespace frameplan::validate {

CrossoverTable shadow_crossovers(const model::ModelsFile& models, const scene::SceneSpec& base,
                                 int max_lights) {
  CrossoverTable t;
  for (std::string_view id : scene::variant_ids(scene::Subsystem::kShadows)) {
    if (models.variants.count(scene::qualified_name(scene::Subsystem::kShadows, id)) != 0) {
      t.variants.emplace_back(id);
    }
  }
  for (int lights = 1; lights <= max_lights; ++lights) {
    std::vector<double> row;
    for (const std::string& v : t.variants) {
      scene::SceneSpec spec = base;
      spec.static_lights = 0;
      spec.dynamic_lights = lights;
      spec.effects = {{scene::Subsystem::kShadows, scene::EffectChoice{false, v}}};
      row.push_back(model::predict_frame(models, spec).frame_ms);
    }
    t.frame_ms.push_back(row);
  }
  for (std::size_t a = 0; a < t.variants.size(); ++a) {
    for (std::size_t b = 0; b < t.variants.size(); ++b) {
      if (a == b) continue;
      // a faster than b at one light count, b faster than a at the next.
      for (std::size_t l = 1; l < t.frame_ms.size(); ++l) {
        if (t.frame_ms[l - 1][a] < t.frame_ms[l - 1][b] && t.frame_ms[l][b] < t.frame_ms[l][a]) {
          t.crossovers.push_back({t.variants[a], t.variants[b], static_cast<int>(l) + 1});
        }
      }
    }
  }
  return t;
}

}  // namespace frameplan::validate
