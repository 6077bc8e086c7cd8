// Synthetic performance rows for the report's tests: frame_ms summaries as the frame
// harness writes them (the spec in features_json), so Measurements reads them as it reads
// a real database.
#pragma once

#include <string>
#include <vector>

#include "frameplan/measure/perf_db.h"
#include "frameplan/validate/tables_data.h"

namespace frameplan::validate::testing {

struct Row {
  std::string variant;
  int dynamic_lights = 1;
  int static_lights = 0;
  double frame_ms = 10;
  std::string mesh = "battleship";
  int objects = 1;
  int particles = 0;
  long long polygons = 9664;
};

inline measure::FlatSummary summary_of(const Row& r) {
  measure::FlatSummary f;
  f.machine.cpu_model = "Test CPU";
  f.machine.cores = 2;
  f.machine.renderer = "test renderer";
  f.machine_key = "testmachine";
  f.configuration.variant = r.variant;
  f.configuration.lights = r.dynamic_lights + r.static_lights;
  f.configuration.dynamic_lights = r.dynamic_lights;
  f.configuration.polygons = r.polygons;
  f.configuration.objects = r.objects;
  f.configuration.particles = r.particles;
  f.configuration.pixels = 320 * 180;
  f.configuration.features_json =
      "{\"spec\":{\"budget_fps\":60.0,\"lights\":{\"dynamic\":" + std::to_string(r.dynamic_lights) +
      ",\"static\":" + std::to_string(r.static_lights) + "},\"mesh\":\"" + r.mesh +
      "\",\"resolution\":[320,180],\"new_field_from_a_later_harness\":[1,2]}}";
  f.summary.metric = "frame_ms";
  f.summary.stats.median = r.frame_ms;
  f.summary.stats.count = 15;
  return f;
}

inline Measurements measurements_of(const std::vector<Row>& rows) {
  std::vector<measure::FlatSummary> flat;
  for (const Row& r : rows) {
    flat.push_back(summary_of(r));
    // Another metric of the same configuration: must be ignored.
    measure::FlatSummary other = summary_of(r);
    other.summary.metric = "shadow_ms";
    other.summary.stats.median = 1;
    flat.push_back(other);
  }
  Measurements m = Measurements::from_summaries(flat);
  m.source = "synthetic";
  return m;
}

// 1000 / fps: the frame time of a given FPS.
inline double ms_for_fps(double fps) { return 1000.0 / fps; }

}  // namespace frameplan::validate::testing
