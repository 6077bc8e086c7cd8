// Synthetic measured rows and candidate forms for the model tests: one place that builds
// a perf-database summary row from a variant, its counts and a frame time.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>

#include "frameplan/measure/perf_db.h"
#include "frameplan/model/basis.h"

namespace frameplan::model::test_rows {

struct RowExtras {
  int objects = 1;
  int particles = 0;
  double relative_mad = 0.002;  // the row's spread, as a share of its median (its weight)
};

// A frame_ms summary of 30 frames on machine "m1", every light dynamic.
inline measure::FlatSummary synthetic_row(const std::string& variant, int lights,
                                          std::int64_t pixels, std::int64_t polygons, double ms,
                                          RowExtras extras = {}) {
  measure::FlatSummary f;
  f.machine_key = "m1";
  f.machine.cpu_model = "test";
  f.configuration.variant = variant;
  f.configuration.lights = lights;
  f.configuration.dynamic_lights = lights;
  f.configuration.polygons = polygons;
  f.configuration.objects = extras.objects;
  f.configuration.particles = extras.particles;
  f.configuration.pixels = pixels;
  f.summary.metric = "frame_ms";
  f.summary.stats.median = ms;
  f.summary.stats.count = 30;
  f.summary.stats.mad = extras.relative_mad * ms;
  return f;
}

// A form named "test" from basis-term texts.
inline ModelForm form_of(std::initializer_list<const char*> terms) {
  ModelForm f;
  f.name = "test";
  for (const char* t : terms) f.terms.push_back(parse_basis_term(t));
  return f;
}

}  // namespace frameplan::model::test_rows
