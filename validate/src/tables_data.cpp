#include "frameplan/validate/tables_data.h"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

namespace frameplan::validate {
namespace {

// Reads the spec the harness stores in features_json; every field is optional (the
// features are free-form and other producers may write fewer or more of them).
void read_spec(const std::string& features_json, MeasuredPoint& p) {
  const nlohmann::json doc = nlohmann::json::parse(features_json, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return;
  const auto spec_it = doc.find("spec");
  if (spec_it == doc.end() || !spec_it->is_object()) return;
  const nlohmann::json& spec = *spec_it;
  if (auto m = spec.find("mesh"); m != spec.end() && m->is_string()) p.mesh = m->get<std::string>();
  if (auto r = spec.find("resolution");
      r != spec.end() && r->is_array() && r->size() == 2 && (*r)[0].is_number_integer() &&
      (*r)[1].is_number_integer()) {
    p.width = (*r)[0].get<int>();
    p.height = (*r)[1].get<int>();
  }
  if (auto b = spec.find("budget_fps"); b != spec.end() && b->is_number() && b->get<double>() > 0) {
    p.budget_fps = b->get<double>();
  }
  if (auto l = spec.find("lights"); l != spec.end() && l->is_object()) {
    const auto s = l->find("static");
    const auto d = l->find("dynamic");
    if (s != l->end() && s->is_number_integer() && d != l->end() && d->is_number_integer()) {
      p.static_lights = s->get<int>();
      p.dynamic_lights = d->get<int>();
    }
  }
}

std::string subsystem_of(const std::string& variant) {
  const auto dot = variant.find('.');
  return dot == std::string::npos ? variant : variant.substr(0, dot);
}

}  // namespace

std::string ReferenceScene::describe() const {
  if (mesh.empty() && width == 0) return "no measurements";
  return (mesh.empty() ? std::string("unnamed mesh") : mesh) + ", " + std::to_string(width) +
         "x" + std::to_string(height);
}

Measurements Measurements::from_summaries(const std::vector<measure::FlatSummary>& rows) {
  Measurements m;
  std::set<std::string> machines;
  // The shadow IoU of each map-size configuration, by run and configuration key.
  std::map<std::pair<std::string, std::string>, double> ious;
  for (const measure::FlatSummary& r : rows) {
    if (r.summary.metric == "shadow_iou" && measure::swept_map_size(r.configuration)) {
      ious[{r.run.run_key, r.configuration.config_key}] = r.summary.stats.median;
    }
  }
  for (const measure::FlatSummary& r : rows) {
    if (r.summary.metric != "frame_ms") continue;
    MeasuredPoint p;
    const measure::ConfigurationRow& c = r.configuration;
    p.config_key = c.config_key;
    p.variant = c.variant;
    p.dynamic_lights = c.dynamic_lights;
    p.static_lights = std::max(0, c.lights - c.dynamic_lights);
    p.polygons = c.polygons;
    p.objects = c.objects;
    p.particles = c.particles;
    read_spec(c.features_json, p);
    p.frame_ms = r.summary.stats.median;
    p.noisy = r.summary.noisy;
    if (!(p.frame_ms > 0)) continue;
    if (const std::optional<int> size = measure::swept_map_size(c)) {
      MapSizePoint s{std::move(p), *size, std::nullopt};
      if (auto it = ious.find({r.run.run_key, c.config_key}); it != ious.end()) s.iou = it->second;
      m.map_size_points_.push_back(std::move(s));
    } else {
      m.points_.push_back(std::move(p));
    }
    machines.insert(r.machine_key);
    if (m.machine.empty()) {
      m.machine = r.machine.cpu_model + ", " + std::to_string(r.machine.cores) + " cores";
      if (!r.machine.renderer.empty()) m.machine += ", " + r.machine.renderer;
      if (!r.machine.mesa_version.empty()) m.machine += ", Mesa " + r.machine.mesa_version;
    }
  }
  if (machines.size() == 1) m.machine_key = *machines.begin();
  if (machines.size() > 1) m.machine += " (and " + std::to_string(machines.size() - 1) + " more)";
  // The reference scene: the most measured (mesh, resolution), per subsystem (the
  // sweeps hold different scenes fixed: the shadow sweep four meshes, the groupings one,
  // the simulation sweeps none that is drawn), and overall the shadows' one.
  auto most_measured = [&](const std::string& subsystem) {
    std::map<std::tuple<std::string, int, int>, std::pair<int, std::int64_t>> counts;
    for (const MeasuredPoint& p : m.points_) {
      if (!subsystem.empty() && subsystem_of(p.variant) != subsystem) continue;
      auto& c = counts[{p.mesh, p.width, p.height}];
      ++c.first;
      c.second = std::max(c.second, p.polygons);
    }
    ReferenceScene out;
    std::tuple<int, std::int64_t, long long> best_key{-1, 0, 0};
    for (const auto& [k, c] : counts) {
      const std::tuple<int, std::int64_t, long long> key{
          c.first, c.second, static_cast<long long>(std::get<1>(k)) * std::get<2>(k)};
      if (key > best_key) {
        best_key = key;
        out = {std::get<0>(k), std::get<1>(k), std::get<2>(k)};
      }
    }
    return out;
  };
  for (const MeasuredPoint& p : m.points_) {
    const std::string s = subsystem_of(p.variant);
    if (m.references_.count(s) == 0) m.references_[s] = most_measured(s);
  }
  m.reference_ = m.has_subsystem("shadows") ? m.references_.at("shadows") : most_measured("");
  return m;
}

void Measurements::trace_reads() const { reads_ = std::make_shared<std::set<std::string>>(); }

void Measurements::read(const MeasuredPoint& p) const {
  if (reads_ != nullptr) reads_->insert(p.config_key);
}

std::set<std::string> Measurements::reads() const { return reads_ != nullptr ? *reads_ : std::set<std::string>{}; }

const ReferenceScene& Measurements::reference_of(const std::string& variant) const {
  const auto it = references_.find(subsystem_of(variant));
  return it != references_.end() ? it->second : reference_;
}

bool Measurements::has_variant(const std::string& variant) const {
  return std::any_of(points_.begin(), points_.end(),
                     [&](const MeasuredPoint& p) { return p.variant == variant; });
}

bool Measurements::has_subsystem(const std::string& subsystem) const {
  return std::any_of(points_.begin(), points_.end(),
                     [&](const MeasuredPoint& p) { return subsystem_of(p.variant) == subsystem; });
}

std::optional<double> Measurements::frame_ms(const std::string& variant, int lights,
                                             LightKind kind) const {
  const ReferenceScene& reference = reference_of(variant);
  for (const MeasuredPoint& p : points_) {
    if (p.variant == variant && p.lights() == lights && p.light_kind() == kind &&
        p.mesh == reference.mesh && p.width == reference.width && p.height == reference.height) {
      read(p);
      return p.frame_ms;
    }
  }
  return std::nullopt;
}

std::vector<int> Measurements::light_counts(const std::string& variant, LightKind kind) const {
  const ReferenceScene& reference = reference_of(variant);
  std::set<int> out;
  for (const MeasuredPoint& p : points_) {
    if (p.variant == variant && p.light_kind() == kind && p.mesh == reference.mesh &&
        p.width == reference.width && p.height == reference.height) {
      out.insert(p.lights());
      read(p);
    }
  }
  return {out.begin(), out.end()};
}

std::vector<MeasuredPoint> Measurements::by_polygons(const std::string& variant,
                                                     int lights) const {
  const ReferenceScene& reference = reference_of(variant);
  std::map<std::int64_t, MeasuredPoint> out;
  for (const MeasuredPoint& p : points_) {
    if (p.variant == variant && p.dynamic_lights == lights && p.static_lights == 0 &&
        p.width == reference.width && p.height == reference.height) {
      out.emplace(p.polygons, p);
    }
  }
  std::vector<MeasuredPoint> v;
  for (auto& [k, p] : out) {
    read(p);
    v.push_back(p);
  }
  return v;
}

std::vector<MeasuredPoint> Measurements::by_quantity(const std::string& variant,
                                                     const std::string& quantity) const {
  std::map<long long, MeasuredPoint> out;
  for (const MeasuredPoint& p : points_) {
    if (p.variant != variant) continue;
    const long long q = quantity == "objects"     ? p.objects
                        : quantity == "particles" ? p.particles
                                                  : p.lights();
    const ReferenceScene& reference = reference_of(variant);
    const bool in_reference = p.mesh == reference.mesh && p.width == reference.width &&
                              p.height == reference.height;
    auto it = out.find(q);
    if (it == out.end()) {
      out.emplace(q, p);
    } else if (in_reference) {
      it->second = p;
    }
  }
  std::vector<MeasuredPoint> v;
  for (auto& [k, p] : out) {
    read(p);
    v.push_back(p);
  }
  return v;
}

Measurements load_measurements_db(const std::string& db_path) {
  const measure::PerfDb db = measure::PerfDb::open(db_path, measure::PerfDb::Mode::kReadOnly);
  Measurements m = Measurements::from_summaries(db.summaries());
  m.source = db_path;
  return m;
}

Measurements load_measurements_csv(const std::string& csv_path) {
  measure::PerfDb db = measure::PerfDb::open(":memory:", measure::PerfDb::Mode::kCreate);
  db.import_csv(csv_path);
  Measurements m = Measurements::from_summaries(db.summaries());
  m.source = csv_path;
  return m;
}

}  // namespace frameplan::validate
