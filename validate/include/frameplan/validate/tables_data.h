// The measurements the report's tables, figures and claim verdicts are computed from: the
// frame_ms summaries of a performance database (or of its CSV export, e.g.
// data/perf/<machine>/reference.csv), one point per configuration, with the scene it ran.
//
// Every number in the report comes from these points (or, where a table says so, from the
// models): nothing is invented for a variant without rows, which the report prints as "not
// measured on this machine".
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "frameplan/measure/perf_db.h"

namespace frameplan::validate {

enum class LightKind { kDynamic, kStatic };

struct MeasuredPoint {
  std::string config_key;
  std::string variant;  // "shadows.shadow_map", "frame.base", ...
  int static_lights = 0;
  int dynamic_lights = 0;
  std::string mesh;  // from the configuration's spec; "" when it does not say
  int width = 0, height = 0;
  std::int64_t polygons = 0;
  int objects = 0;
  int particles = 0;
  double budget_fps = 60;
  double frame_ms = 0;  // the median
  bool noisy = false;

  int lights() const { return static_lights + dynamic_lights; }
  LightKind light_kind() const {
    return dynamic_lights == 0 && static_lights > 0 ? LightKind::kStatic : LightKind::kDynamic;
  }
  double fps() const { return frame_ms > 0 ? 1000.0 / frame_ms : 0.0; }
};

// A configuration measured at a map (or table) size of its own (measure::swept_map_size):
// a point of what accuracy costs in time per parameter, kept apart from the points the
// tables compare at each algorithm's defaults.
struct MapSizePoint {
  MeasuredPoint point;  // variant, scene and frame time
  int map_size = 0;
  // The accuracy `bench` measured beside it (a sweep with "accuracy": true): the median
  // over its frames of the pooled IoU against the ray cast; nullopt when not measured.
  std::optional<double> iou;
};

// The scene the tables and the by-light figures hold fixed.
struct ReferenceScene {
  std::string mesh;
  int width = 0, height = 0;
  std::string describe() const;  // "battleship, 640x360"
};

class Measurements {
 public:
  Measurements() = default;
  // frame_ms summaries (and the map-size points' shadow_iou); other metrics are skipped.
  // A configuration whose features JSON cannot be read keeps the counts of its row
  // (lights, polygons, pixels).
  static Measurements from_summaries(const std::vector<measure::FlatSummary>& rows);

  const std::vector<MeasuredPoint>& points() const { return points_; }
  bool empty() const { return points_.empty(); }
  // Whether any point measured `variant` (qualified, "shadows.mccool").
  bool has_variant(const std::string& variant) const;
  // Whether any point measured a variant of `subsystem` ("shadows").
  bool has_subsystem(const std::string& subsystem) const;

  // The (mesh, resolution) with the most points; ties go to more polygons, then more
  // pixels. Empty when there are no points.
  // Overall: the shadows' reference scene when there are shadow rows.
  const ReferenceScene& reference() const { return reference_; }
  // The reference scene of `variant`'s subsystem (the queries below use it).
  const ReferenceScene& reference_of(const std::string& variant) const;
  // The median frame time of `variant` with `lights` lights of `kind` in the reference
  // scene (objects and particles as measured); nullopt when not measured.
  std::optional<double> frame_ms(const std::string& variant, int lights, LightKind kind) const;
  // The light counts `variant` was measured at in the reference scene, ascending.
  std::vector<int> light_counts(const std::string& variant, LightKind kind) const;
  // Points of `variant` at `lights` dynamic lights and the reference resolution, any mesh,
  // by polygons ascending (frame time against polygons).
  std::vector<MeasuredPoint> by_polygons(const std::string& variant, int lights) const;
  // Points of `variant` in the reference resolution by objects (physics) or particles.
  std::vector<MeasuredPoint> by_quantity(const std::string& variant,
                                         const std::string& quantity) const;

  // Every configuration measured at a map size of its own, in row order.
  const std::vector<MapSizePoint>& map_size_points() const { return map_size_points_; }

  // Which configurations the report reads: after trace_reads(), every query above and
  // every reader that iterates points() (through read()) records the configuration keys of
  // the points whose numbers it used; `report --measure` measures exactly those.
  void trace_reads() const;
  void read(const MeasuredPoint& p) const;
  std::set<std::string> reads() const;

  std::string machine;      // one line: CPU, cores, renderer
  std::string machine_key;  // "" when the rows come from several machines
  std::string source;       // the database or CSV path

 private:
  std::vector<MeasuredPoint> points_;
  std::vector<MapSizePoint> map_size_points_;
  ReferenceScene reference_;
  std::map<std::string, ReferenceScene> references_;  // by subsystem
  mutable std::shared_ptr<std::set<std::string>> reads_;  // null: not traced
};

// Reads a performance database (read-only).
Measurements load_measurements_db(const std::string& db_path);
// Reads a CSV export (`frameplan db export --csv`) through an in-memory database, so the
// file is checked exactly as `frameplan db import` checks it (errors name file and line).
Measurements load_measurements_csv(const std::string& csv_path);

}  // namespace frameplan::validate
