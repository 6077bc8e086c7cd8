#include "frameplan/validate/figures_accuracy.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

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
      out.points.push_back({string_at(r, "variant", where),
                            1.0 - number_at(*shadow, "iou", where + ".shadow"),
                            number_at(r, "frame_ms", where)});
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
    for (const AccuracyPoint& p : a.points) {
      const auto dot = p.variant.find('.');
      FigureSeries s;
      s.title = dot == std::string::npos ? p.variant : p.variant.substr(dot + 1);
      s.points.emplace_back(p.cost_ms, p.error);
      s.labels = true;
      f.series.push_back(std::move(s));
    }
    if (f.series.empty()) {
      out.missing.push_back({f.thesis, f.title, "no rows in " + a.source});
      continue;
    }
    out.figures.push_back(std::move(f));
  }
  return out;
}

}  // namespace frameplan::validate
