#include "frameplan/measure/counters_json.h"

#include <nlohmann/json.hpp>

#include "frameplan/render/frame_stats.h"

namespace frameplan::measure {

nlohmann::json counters_json(const render::FrameCounters& c) {
  return {{"draw_calls", c.draw_calls},
          {"triangles", c.triangles},
          {"fragments", c.fragments},
          {"fragments_ambient", c.fragments_ambient},
          {"fragments_lighting", c.fragments_lighting},
          {"silhouette_edges", c.silhouette_edges},
          {"shadow_volume_triangles", c.shadow_volume_triangles}};
}

nlohmann::json counters_json(const render::FrameCounters& c, const nlohmann::json& also) {
  nlohmann::json j = counters_json(c);
  j.update(also);
  return j;
}

}  // namespace frameplan::measure
