// The fitting pipeline's helpers; what each does is in fit_helpers.h.
#include "fit_helpers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <tuple>

#include "frameplan/scene/mesh_properties.h"

namespace frameplan::model::fitting {

using Json = nlohmann::json;

std::string subsystem_of(const std::string& variant) {
  const std::size_t dot = variant.find('.');
  return dot == std::string::npos ? variant : variant.substr(0, dot);
}

std::string describe(const measure::FlatSummary& r) {
  const auto& c = r.configuration;
  std::string s =
      "lights=" + std::to_string(c.lights) + " dynamic=" + std::to_string(c.dynamic_lights) +
      " polygons=" + std::to_string(c.polygons) + " pixels=" + std::to_string(c.pixels) +
      " measured " + std::to_string(r.summary.stats.median) + " ms";
  if (r.summary.noisy) s += " (flagged noisy)";
  return s;
}

NoiseFloor noise_floor(const std::vector<const measure::FlatSummary*>& list, bool twins,
                       const RepeatSpread& repeats) {
  NoiseFloor n;
  std::vector<double> spread, half, repeat;
  std::map<std::tuple<int, std::int64_t, int, int, std::int64_t>, std::vector<double>> by_work;
  for (const measure::FlatSummary* r : list) {
    const measure::Summary& st = r->summary.stats;
    if (!(st.median > 0)) continue;
    ++n.rows;
    n.noisy_rows += r->summary.noisy ? 1 : 0;
    spread.push_back(st.mad / st.median);
    half.push_back(0.5 * (st.ci_high - st.ci_low) / st.median);
    const auto& c = r->configuration;
    by_work[{c.lights, c.polygons, c.objects, c.particles, c.pixels}].push_back(st.median);
    if (auto it = repeats.find(r); it != repeats.end()) repeat.push_back(it->second);
    if (c.features_json.find("\"pinned\"") != std::string::npos) {
      const Json f = Json::parse(c.features_json, nullptr, false);
      if (f.is_object() && f.contains("cpus") && f["cpus"].is_object() &&
          f["cpus"].value("pinned", -1) >= 0) {
        ++n.pinned_rows;
      }
    }
  }
  n.repeated = static_cast<int>(repeat.size());
  if (!repeat.empty()) {
    n.repeat_median = quantile(repeat, 0.5);
    n.repeat_p95 = quantile(repeat, 0.95);
  }
  n.spread_median = quantile(spread, 0.5);
  n.ci_half_median = quantile(half, 0.5);
  if (twins) {
    std::vector<double> diffs;
    for (const auto& [key, v] : by_work) {
      if (v.size() != 2) continue;
      diffs.push_back(std::fabs(v[0] - v[1]) / (0.5 * (v[0] + v[1])) / std::sqrt(2.0));
    }
    n.twin_pairs = static_cast<int>(diffs.size());
    n.twin_median = quantile(diffs, 0.5);
    n.twin_p95 = quantile(diffs, 0.95);
  }
  return n;
}

double distance_to_target(const CvResult& a, const CvResult& b) {
  double sum = 0;
  int parts = 0;
  for (const CvResult* r : {&a, &b}) {
    if (r->predictions == 0) continue;
    sum += target_distance(*r);
    ++parts;
  }
  return parts == 0 ? 1e300 : sum / parts;
}

std::string form_tried(const std::string& name, const std::vector<std::string>& replaces,
                       const CvResult& lights, const CvResult& meshes, double distance,
                       const std::string& count_name) {
  std::string line = name;
  for (std::size_t k = 0; k < replaces.size(); ++k) {
    line += (k == 0 ? " over the base without " : ", ") + replaces[k];
  }
  char buf[160];
  if (lights.predictions > 0) {
    std::snprintf(buf, sizeof buf, ": by %s %.1f%% / %.1f%%", count_name.c_str(),
                  100 * lights.median_abs_rel_error, 100 * lights.p95_abs_rel_error);
  } else {
    std::snprintf(buf, sizeof buf, ": by %s n/a", count_name.c_str());
  }
  line += buf;
  if (meshes.predictions > 0) {
    std::snprintf(buf, sizeof buf, ", by mesh %.1f%% / %.1f%%", 100 * meshes.median_abs_rel_error,
                  100 * meshes.p95_abs_rel_error);
    line += buf;
  }
  if (distance < 1e299) {
    std::snprintf(buf, sizeof buf, "; %.2f from the targets", distance);
    line += buf;
  }
  return line;
}

HeldOut pool(const std::vector<const CvResult*>& results,
             const std::vector<const std::vector<const measure::FlatSummary*>*>& lists) {
  HeldOut h;
  std::vector<double> errors, clean;
  int inside = 0, inside_raw = 0;
  for (std::size_t k = 0; k < results.size(); ++k) {
    const CvResult& r = *results[k];
    errors.insert(errors.end(), r.abs_rel_errors.begin(), r.abs_rel_errors.end());
    for (bool b : r.inside90) inside += b ? 1 : 0;
    for (bool b : r.inside90_raw) inside_raw += b ? 1 : 0;
    for (std::size_t i = 0; i < r.abs_rel_errors.size(); ++i) {
      if (!(*lists[k])[r.row_index[i]]->summary.noisy) clean.push_back(r.abs_rel_errors[i]);
    }
  }
  h.predictions = static_cast<int>(errors.size());
  if (h.predictions == 0) return h;
  h.median_abs_rel_error = quantile(errors, 0.5);
  h.p95_abs_rel_error = quantile(errors, 0.95);
  h.coverage90 = inside / static_cast<double>(h.predictions);
  h.coverage90_raw = inside_raw / static_cast<double>(h.predictions);
  h.clean_predictions = static_cast<int>(clean.size());
  h.clean_median_abs_rel_error = quantile(clean, 0.5);
  h.clean_p95_abs_rel_error = quantile(clean, 0.95);
  return h;
}

std::vector<std::string> labels_of(const std::vector<Observation>& rows) {
  std::vector<std::string> out;
  for (const Observation& r : rows) out.push_back(r.group);
  return out;
}

std::vector<Observation> without(const std::vector<Observation>& rows,
                                 const std::vector<std::string>& labels, const std::string& g) {
  std::vector<Observation> out;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (labels[i] != g) out.push_back(rows[i]);
  }
  return out;
}

void append(std::vector<double>& to, const std::vector<double>& v) {
  to.insert(to.end(), v.begin(), v.end());
}

std::vector<Observation> observations(const std::vector<const measure::FlatSummary*>& list,
                                      bool by_mesh) {
  std::vector<Observation> obs;
  for (const measure::FlatSummary* r : list) {
    const auto& c = r->configuration;
    Observation o = observation_of(c);
    o.frame_ms = r->summary.stats.median;
    // The standard error of a median: 1.2533 sigma / sqrt(n), sigma = 1.4826 MAD.
    o.sigma_ms = 1.2533 * 1.4826 * r->summary.stats.mad /
                 std::sqrt(std::max<double>(1, static_cast<double>(r->summary.stats.count)));
    o.group = by_mesh ? "mesh=" + std::to_string(c.objects > 0 ? c.polygons / c.objects : 0)
                      : "lights=" + std::to_string(c.lights);
    obs.push_back(o);
  }
  return obs;
}

std::vector<std::string> worst_rows(const std::vector<const measure::FlatSummary*>& list,
                                    const CvResult& cv, const char* how) {
  std::vector<std::size_t> order(cv.abs_rel_errors.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return cv.abs_rel_errors[a] > cv.abs_rel_errors[b];
  });
  std::vector<std::string> lines;
  for (std::size_t k = 0; k < std::min<std::size_t>(3, order.size()); ++k) {
    char pct[32];
    std::snprintf(pct, sizeof pct, "%.1f%%", 100 * cv.abs_rel_errors[order[k]]);
    lines.push_back(std::string(how) + " " + pct + ": " + describe(*list[cv.row_index[order[k]]]));
  }
  return lines;
}

std::string format_groups(const GroupErrors& errors, const std::string& how) {
  std::vector<std::string> order;
  for (const auto& [g, e] : errors) order.push_back(g);
  const auto count_of = [](const std::string& g) {
    return std::strtoll(g.c_str() + g.find('=') + 1, nullptr, 10);
  };
  std::sort(order.begin(), order.end(),
            [&](const std::string& a, const std::string& b) { return count_of(a) < count_of(b); });
  std::string line = how + ":";
  for (const std::string& g : order) {
    std::string name = g.substr(g.find('=') + 1);
    if (g.rfind("mesh=", 0) == 0) {
      for (const scene::BuiltinMeshProperties& b : scene::builtin_mesh_properties()) {
        if (std::to_string(b.properties.faces) == name) {
          name = std::string(b.name) + " (" + name + " faces)";
        }
      }
    }
    const std::vector<double>& e = errors.at(g);
    char buf[160];
    if (e.size() == 1) {
      std::snprintf(buf, sizeof buf, "%s %s %.1f%%", g == order.front() ? "" : ";", name.c_str(),
                    100 * e.front());
    } else {
      std::snprintf(buf, sizeof buf, "%s %s %.1f%% / %.1f%% (%zu rows)",
                    g == order.front() ? "" : ";", name.c_str(), 100 * quantile(e, 0.5),
                    100 * quantile(e, 0.95), e.size());
    }
    line += buf;
  }
  return line;
}

void held_out_rows(std::vector<HeldOutRow>& out_rows,
                   const std::vector<const measure::FlatSummary*>& list,
                   const std::vector<Observation>& obs, const CvResult& cv,
                   const std::string& how) {
  for (std::size_t k = 0; k < cv.abs_rel_errors.size(); ++k) {
    const std::size_t i = cv.row_index[k];
    out_rows.push_back({how, obs[i].group, list[i]->configuration.config_key, obs[i].frame_ms,
                        cv.predicted_ms[k], cv.base_ms[k],
                        k < cv.inside90.size() && cv.inside90[k]});
  }
}

}  // namespace frameplan::model::fitting
