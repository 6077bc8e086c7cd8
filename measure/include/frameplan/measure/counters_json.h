// A frame's work counters as JSON, the one spelling of their keys: the database's samples
// (bench, timelines) and `run --json` write them through here.
#pragma once

#include <nlohmann/json_fwd.hpp>

namespace frameplan::render {
struct FrameCounters;
}

namespace frameplan::measure {

// draw_calls, triangles, fragments (all, ambient, lighting), silhouette_edges and
// shadow_volume_triangles; callers add what else they record beside them.
nlohmann::json counters_json(const render::FrameCounters& c);
// The same with the keys of `also` (an object) beside them.
nlohmann::json counters_json(const render::FrameCounters& c, const nlohmann::json& also);

}  // namespace frameplan::measure
