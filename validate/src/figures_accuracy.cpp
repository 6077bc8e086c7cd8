#include "frameplan/validate/figures_accuracy.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "frameplan/validate/tables_data.h"

namespace frameplan::validate {
namespace {

using Json = nlohmann::json;

double number_at(const Json& row, const char* key, const std::string& where) {
  const auto it = row.find(key);
  if (it == row.end() || !it->is_number()) {
    throw std::invalid_argument(where + "." + key + ": expected a number");
  }
  return it->get<double>();
}

std::string string_at(const Json& row, const char* key, const std::string& where) {
  const auto it = row.find(key);
  if (it == row.end() || !it->is_string()) {
    throw std::invalid_argument(where + "." + key + ": expected a string");
  }
  return it->get<std::string>();
}

}  // namespace

AccuracySubsystem parse_accuracy_json(const std::string& text, const std::string& source) {
  const Json doc = Json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) {
    throw std::invalid_argument(source + ": expected the JSON object `frameplan accuracy --json` "
                                         "prints");
  }
  AccuracySubsystem out;
  out.source = source;
  out.subsystem = string_at(doc, "subsystem", source + ": $");
  if (out.subsystem == "shadows") {
    out.error_measure = kShadowErrorMeasure;
    out.cost_measure = "frame time (ms)";
    const auto rows = doc.find("algorithms");
    if (rows == doc.end() || !rows->is_array()) {
      throw std::invalid_argument(source + ": $.algorithms: expected an array");
    }
    for (std::size_t i = 0; i < rows->size(); ++i) {
      const std::string where = source + ": $.algorithms[" + std::to_string(i) + "]";
      const Json& r = (*rows)[i];
      const auto shadow = r.find("shadow");
      if (shadow == r.end() || !shadow->is_object()) {
        throw std::invalid_argument(where + ".shadow: expected an object with the shadow's iou");
      }
      AccuracyPoint point{string_at(r, "variant", where),
                          1.0 - number_at(*shadow, "iou", where + ".shadow"),
                          number_at(r, "frame_ms", where)};
      if (r.contains("map_size")) {
        const double size = number_at(r, "map_size", where);
        if (!(size >= 0 && size <= 65536 && size == std::floor(size))) {
          throw std::invalid_argument(where + ".map_size: expected a whole number of texels");
        }
        point.map_size = static_cast<int>(size);
      }
      out.points.push_back(point);
    }
  } else if (out.subsystem == "physics" || out.subsystem == "particles") {
    out.cost_measure = "time per step (ms)";
    const auto rows = doc.find("levels");
    if (rows == doc.end() || !rows->is_array()) {
      throw std::invalid_argument(source + ": $.levels: expected an array");
    }
    for (std::size_t i = 0; i < rows->size(); ++i) {
      const std::string where = source + ": $.levels[" + std::to_string(i) + "]";
      const Json& r = (*rows)[i];
      out.points.push_back({string_at(r, "variant", where), number_at(r, "error", where),
                            number_at(r, "time_per_step_ms", where)});
      if (out.error_measure.empty()) {
        if (const auto m = r.find("error_measure"); m != r.end() && m->is_string()) {
          out.error_measure = m->get<std::string>();
        }
      }
    }
  } else {
    throw std::invalid_argument(source + ": $.subsystem: expected shadows, physics or particles, "
                                         "got \"" + out.subsystem + "\"");
  }
  return out;
}

AccuracySubsystem read_accuracy_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot read the accuracy file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_accuracy_json(text.str(), path);
}

FigureSet accuracy_figures(const std::vector<AccuracySubsystem>& subsystems) {
  FigureSet out;
  for (const AccuracySubsystem& a : subsystems) {
    FigureSpec f;
    f.file = "accuracy_" + a.subsystem;
    f.thesis = "Accuracy";
    f.title = a.subsystem + ": error against cost";
    f.caption = "Each variant's error (" + a.error_measure + ") against its " + a.cost_measure +
                ", from " + a.source + ".";
    f.xlabel = a.cost_measure;
    f.ylabel = "error";
    f.scatter = true;
    std::map<std::string, FigureSeries> by_size;  // the map-size series, per variant
    for (const AccuracyPoint& p : a.points) {
      const auto dot = p.variant.find('.');
      if (p.map_size > 0) {
        FigureSeries& s = by_size[p.variant];
        s.title = dot == std::string::npos ? p.variant : p.variant.substr(dot + 1);
        s.points.emplace_back(p.cost_ms, p.error);
        continue;
      }
      FigureSeries s;
      s.title = dot == std::string::npos ? p.variant : p.variant.substr(dot + 1);
      s.points.emplace_back(p.cost_ms, p.error);
      s.labels = true;
      f.series.push_back(std::move(s));
    }
    std::optional<FigureSpec> series_figure;
    if (!by_size.empty()) {
      FigureSpec g;
      g.file = "accuracy_" + a.subsystem + "_map_size";
      g.thesis = "C4";
      g.title = a.subsystem + ": error against cost by map size";
      std::set<int> measured;
      for (const AccuracyPoint& p : a.points) {
        if (p.map_size > 0) measured.insert(p.map_size);
      }
      std::string sizes;
      for (int size : measured) sizes += (sizes.empty() ? " " : ", ") + std::to_string(size);
      g.caption = "Each map-based algorithm at map (or table) sizes of" + sizes +
                  " texels: its error (" + a.error_measure + ") against its " + a.cost_measure +
                  ", from " + (a.series_source.empty() ? a.source : a.series_source) +
                  "; a line per algorithm, larger maps to the right.";
      g.xlabel = a.cost_measure;
      g.ylabel = "error";
      for (auto& [variant, s] : by_size) {
        std::sort(s.points.begin(), s.points.end());
        g.series.push_back(std::move(s));
      }
      series_figure = std::move(g);
    }
    if (f.series.empty()) {
      out.missing.push_back({f.thesis, f.title, "no rows in " + a.source});
    } else {
      out.figures.push_back(std::move(f));
    }
    if (series_figure) out.figures.push_back(std::move(*series_figure));
  }
  return out;
}

std::vector<AccuracyPoint> map_size_series(const Measurements& m, std::string& scene) {
  using Scene = std::tuple<std::string, int, int, int, int>;  // mesh, w, h, static, dynamic
  std::map<Scene, std::vector<const MapSizePoint*>> by_scene;
  for (const MapSizePoint& s : m.map_size_points()) {
    if (!s.iou) continue;
    const MeasuredPoint& p = s.point;
    by_scene[{p.mesh, p.width, p.height, p.static_lights, p.dynamic_lights}].push_back(&s);
  }
  const auto best = std::max_element(by_scene.begin(), by_scene.end(), [](const auto& a, const auto& b) {
    return a.second.size() < b.second.size();
  });
  std::vector<AccuracyPoint> out;
  if (best == by_scene.end()) return out;
  const auto& [mesh, width, height, static_lights, dynamic_lights] = best->first;
  scene = (mesh.empty() ? std::string("unnamed mesh") : mesh) + ", " + std::to_string(width) + "x" +
          std::to_string(height) + ", " +
          (dynamic_lights > 0 ? std::to_string(dynamic_lights) + " dynamic"
                              : std::to_string(static_lights) + " static") +
          (static_lights + dynamic_lights == 1 ? " light" : " lights");
  // A configuration measured in several runs keeps its fastest (as the models do: a slow
  // stretch of the machine only slows a row down).
  std::map<std::pair<std::string, int>, const MapSizePoint*> fastest;
  for (const MapSizePoint* s : best->second) {
    const MapSizePoint*& f = fastest[{s->point.variant, s->map_size}];
    if (f == nullptr || s->point.frame_ms < f->point.frame_ms) f = s;
  }
  for (const auto& [key, s] : fastest) {
    m.read(s->point);
    out.push_back({s->point.variant, 1.0 - *s->iou, s->point.frame_ms, s->map_size});
  }
  return out;
}

}  // namespace frameplan::validate
