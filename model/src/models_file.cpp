#include "frameplan/model/models_file.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "frameplan/model/model_forms.h"
#include "frameplan/model/work_features.h"
#include "frameplan/scene/features.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::model {
namespace {

using Json = nlohmann::json;

Json cv_json(const CvResult& r) {
  return {{"folds", r.folds},
          {"predictions", r.predictions},
          {"median_abs_rel_error", r.median_abs_rel_error},
          {"p95_abs_rel_error", r.p95_abs_rel_error},
          {"coverage90", r.coverage90},
          {"coverage90_raw", r.coverage90_raw}};
}

Json noise_json(const NoiseFloor& n) {
  return {{"rows", n.rows},
          {"noisy_rows", n.noisy_rows},
          {"spread_median", n.spread_median},
          {"ci_half_median", n.ci_half_median},
          {"twin_pairs", n.twin_pairs},
          {"twin_median", n.twin_median},
          {"twin_p95", n.twin_p95},
          {"repeated", n.repeated},
          {"repeat_median", n.repeat_median},
          {"repeat_p95", n.repeat_p95},
          {"pinned_rows", n.pinned_rows}};
}

NoiseFloor noise_from(const Json& j) {
  NoiseFloor n;
  n.rows = j.at("rows").get<int>();
  n.noisy_rows = j.at("noisy_rows").get<int>();
  n.spread_median = j.at("spread_median").get<double>();
  n.ci_half_median = j.at("ci_half_median").get<double>();
  n.twin_pairs = j.value("twin_pairs", 0);
  n.twin_median = j.value("twin_median", 0.0);
  n.twin_p95 = j.value("twin_p95", 0.0);
  n.repeated = j.value("repeated", 0);
  n.repeat_median = j.value("repeat_median", 0.0);
  n.repeat_p95 = j.value("repeat_p95", 0.0);
  n.pinned_rows = j.value("pinned_rows", 0);
  return n;
}

Json held_out_json(const HeldOut& h) {
  return {{"predictions", h.predictions},
          {"median_abs_rel_error", h.median_abs_rel_error},
          {"p95_abs_rel_error", h.p95_abs_rel_error},
          {"coverage90", h.coverage90},
          {"coverage90_raw", h.coverage90_raw},
          {"clean_predictions", h.clean_predictions},
          {"clean_median_abs_rel_error", h.clean_median_abs_rel_error},
          {"clean_p95_abs_rel_error", h.clean_p95_abs_rel_error}};
}

HeldOut held_out_from(const Json& j) {
  HeldOut h;
  h.predictions = j.at("predictions").get<int>();
  h.median_abs_rel_error = j.at("median_abs_rel_error").get<double>();
  h.p95_abs_rel_error = j.at("p95_abs_rel_error").get<double>();
  h.coverage90 = j.at("coverage90").get<double>();
  h.coverage90_raw = j.value("coverage90_raw", h.coverage90);
  h.clean_predictions = j.value("clean_predictions", 0);
  h.clean_median_abs_rel_error = j.value("clean_median_abs_rel_error", 0.0);
  h.clean_p95_abs_rel_error = j.value("clean_p95_abs_rel_error", 0.0);
  return h;
}

CvResult cv_from(const Json& j) {
  CvResult r;
  r.folds = j.at("folds").get<int>();
  r.predictions = j.at("predictions").get<int>();
  r.median_abs_rel_error = j.at("median_abs_rel_error").get<double>();
  r.p95_abs_rel_error = j.at("p95_abs_rel_error").get<double>();
  r.coverage90 = j.at("coverage90").get<double>();
  r.coverage90_raw = j.value("coverage90_raw", r.coverage90);
  return r;
}

}  // namespace

Observation observation_of(const measure::ConfigurationRow& c) {
  // One variant per measured configuration: the frame has illumination low only when
  // that is the variant measured.
  // The row's mesh: the name its spec gives (features_json), else found by face count.
  // The objects in view: from the layout of its spec (scene::visible_objects), else all.
  std::string mesh;
  LayoutWork layout;
  const Json features = Json::parse(c.features_json, nullptr, false);
  if (features.is_object() && features.contains("spec") && features["spec"].is_object()) {
    const Json& spec = features["spec"];
    if (spec.contains("mesh") && spec["mesh"].is_string()) mesh = spec["mesh"].get<std::string>();
    try {
      layout = layout_work(scene::features(scene::parse_scene(spec.dump(), "row")));
    } catch (const std::exception&) {
      layout = {};  // a spec this build cannot read: every object counts, none covers
    }
  }
  const std::int64_t faces = c.objects > 0 ? c.polygons / c.objects : c.polygons;
  return part_observation(
      scene_observation(c.lights - c.dynamic_lights, c.dynamic_lights, c.polygons, c.objects,
                        c.particles, c.pixels, mesh_for_row(mesh, faces), layout),
      c.variant, c.variant == "illumination.low");
}

namespace {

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

// Kept row -> (slowest - fastest) / fastest of its configuration's runs.
using RepeatSpread = std::map<const measure::FlatSummary*, double>;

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

// How far a form's held-out errors are from the targets (median 5%, p95 15%): the worse
// of the two ratios, averaged over the hold-outs that could be made.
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

// One line of VariantModel::forms_tried: a candidate's held-out errors and its distance to
// the targets, the one chosen marked.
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
    std::snprintf(buf, sizeof buf, ", by mesh %.1f%% / %.1f%%",
                  100 * meshes.median_abs_rel_error, 100 * meshes.p95_abs_rel_error);
    line += buf;
  }
  if (distance < 1e299) {
    std::snprintf(buf, sizeof buf, "; %.2f from the targets", distance);
    line += buf;
  }
  return line;
}

// Pools held-out results; `lists` gives each result's rows (for the noisy flags).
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

// The rows whose group under `labels` (one per row) is not `g`.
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

}  // namespace

ModelsFile fit_models(const std::vector<measure::FlatSummary>& all_rows, const std::string& source,
                      const std::string& machine_key, const FitOptions& options) {
  // A row measured at a map size other than its algorithm's own belongs to the
  // accuracy-against-time series (measure::swept_map_size); no form has a map-size term.
  std::vector<measure::FlatSummary> rows;
  rows.reserve(all_rows.size());
  for (const measure::FlatSummary& r : all_rows) {
    if (!measure::swept_map_size(r.configuration)) rows.push_back(r);
  }
  ModelsFile out;
  out.source = source;
  std::set<std::string> machines;
  for (const auto& r : rows) {
    if (r.summary.metric == "frame_ms") machines.insert(r.machine_key);
  }
  if (machines.empty()) throw std::invalid_argument(source + ": no frame_ms summaries to fit");
  if (machine_key.empty() && machines.size() > 1) {
    throw std::invalid_argument(source + ": rows from " + std::to_string(machines.size()) +
                                " machines; choose one (a model is per machine)");
  }
  out.machine_key = machine_key.empty() ? *machines.begin() : machine_key;

  // A configuration measured in several runs keeps its fastest median: a slow stretch of
  // the machine (seconds long, steady within a row, so the row's interval cannot see it)
  // only slows a row down and rarely hits two runs minutes apart. Undisturbed, the
  // fastest of two is low by about half a row's own spread
  // (data/perf/84017e46351272e3/README.md).
  struct Runs {
    const measure::FlatSummary* fastest;
    double slowest_ms;
    int count;
  };
  std::map<std::string, Runs> runs;  // by config_key
  for (const auto& r : rows) {
    if (r.machine_key != out.machine_key || r.summary.metric != "frame_ms") continue;
    if (r.configuration.config_key.empty()) continue;  // no key: a row of its own
    const double ms = r.summary.stats.median;
    auto [it, fresh] = runs.try_emplace(r.configuration.config_key, Runs{&r, ms, 1});
    if (fresh) continue;
    Runs& k = it->second;
    ++k.count;
    k.slowest_ms = std::max(k.slowest_ms, ms);
    if (ms < k.fastest->summary.stats.median) k.fastest = &r;
  }
  RepeatSpread repeats;
  for (const auto& [key, k] : runs) {
    const double best = k.fastest->summary.stats.median;
    if (k.count > 1 && best > 0) repeats[k.fastest] = (k.slowest_ms - best) / best;
  }

  std::map<std::string, std::vector<const measure::FlatSummary*>> by_variant;
  std::string renderer;
  int cores = 0, timed_passes = 0;
  for (const auto& r : rows) {
    if (r.machine_key != out.machine_key) continue;
    if ((r.summary.metric == "ambient_ms" || r.summary.metric == "lighting_ms" ||
         r.summary.metric == "shadow_ms") &&
        r.summary.stats.median > 0) {
      ++timed_passes;
    }
    if (r.summary.metric != "frame_ms") continue;
    if (!r.configuration.config_key.empty() && runs.at(r.configuration.config_key).fastest != &r) {
      continue;  // a slower repeat of a configuration
    }
    if (out.machine.empty()) {
      record_machine(out, r.machine);
      out.git_revision = r.run.git_revision;
      renderer = r.machine.renderer;
      cores = r.machine.cores;
    }
    ++out.source_rows;
    by_variant[r.configuration.variant].push_back(&r);
  }
  if (by_variant.count("frame.base") == 0) {
    throw std::invalid_argument(source +
                                ": no frame.base rows; the base frame is what every "
                                "variant's increment is measured against");
  }

  // Observations of a variant's rows, grouped by light count and by mesh (triangles per
  // object), and the measured spread as each row's sigma.
  auto observations = [](const std::vector<const measure::FlatSummary*>& list, bool by_mesh) {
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
  };
  auto worst_rows = [](const std::vector<const measure::FlatSummary*>& list, const CvResult& cv,
                       const char* how) {
    std::vector<std::size_t> order(cv.abs_rel_errors.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return cv.abs_rel_errors[a] > cv.abs_rel_errors[b];
    });
    std::vector<std::string> lines;
    for (std::size_t k = 0; k < std::min<std::size_t>(3, order.size()); ++k) {
      char pct[32];
      std::snprintf(pct, sizeof pct, "%.1f%%", 100 * cv.abs_rel_errors[order[k]]);
      lines.push_back(std::string(how) + " " + pct + ": " +
                      describe(*list[cv.row_index[order[k]]]));
    }
    return lines;
  };

  // Each held-out group's median and p95 (its rows' errors in `cv`), in the order of the
  // groups' counts (lights, faces, objects, particles); a mesh group named by its built-in
  // mesh when one has its faces. Each variant's errors are also pooled per subsystem.
  using GroupErrors = std::map<std::string, std::vector<double>>;
  std::map<std::string, std::map<std::string, GroupErrors>> pooled_groups;  // subsystem, how
  auto format_groups = [](const GroupErrors& errors, const std::string& how) {
    std::vector<std::string> order;
    for (const auto& [g, e] : errors) order.push_back(g);
    const auto count_of = [](const std::string& g) {
      return std::strtoll(g.c_str() + g.find('=') + 1, nullptr, 10);
    };
    std::sort(order.begin(), order.end(), [&](const std::string& a, const std::string& b) {
      return count_of(a) < count_of(b);
    });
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
        std::snprintf(buf, sizeof buf, "%s %s %.1f%%", g == order.front() ? "" : ";",
                      name.c_str(), 100 * e.front());
      } else {
        std::snprintf(buf, sizeof buf, "%s %s %.1f%% / %.1f%% (%zu rows)",
                      g == order.front() ? "" : ";", name.c_str(), 100 * quantile(e, 0.5),
                      100 * quantile(e, 0.95), e.size());
      }
      line += buf;
    }
    return line;
  };
  auto group_errors = [&](const std::string& variant, const std::vector<Observation>& obs,
                          const CvResult& cv, const std::string& how) {
    GroupErrors errors;
    for (std::size_t k = 0; k < cv.abs_rel_errors.size(); ++k) {
      errors[obs[cv.row_index[k]].group].push_back(cv.abs_rel_errors[k]);
    }
    GroupErrors& pool = pooled_groups[subsystem_of(variant)][how];
    for (const auto& [g, e] : errors) pool[g].insert(pool[g].end(), e.begin(), e.end());
    return format_groups(errors, how);
  };

  auto held_out_rows = [](std::vector<HeldOutRow>& out_rows,
                          const std::vector<const measure::FlatSummary*>& list,
                          const std::vector<Observation>& obs, const CvResult& cv,
                          const std::string& how) {
    for (std::size_t k = 0; k < cv.abs_rel_errors.size(); ++k) {
      const std::size_t i = cv.row_index[k];
      out_rows.push_back({how, obs[i].group, list[i]->configuration.config_key, obs[i].frame_ms,
                          cv.predicted_ms[k], cv.base_ms[k],
                          k < cv.inside90.size() && cv.inside90[k]});
    }
  };

  // 1. The base frame.
  const auto& base_list = by_variant.at("frame.base");
  const std::vector<Observation> base_lights = observations(base_list, false);
  const std::vector<Observation> base_meshes = observations(base_list, true);
  const std::vector<ModelForm> base_candidates = candidate_forms("frame.base");
  std::size_t base_best = 0;
  double best_score = 0;
  std::vector<CvResult> base_cv_l, base_cv_m;
  std::vector<std::string> base_tried;
  for (std::size_t k = 0; k < base_candidates.size(); ++k) {
    base_cv_l.push_back(cross_validate(base_candidates[k], base_lights, options));
    base_cv_m.push_back(cross_validate(base_candidates[k], base_meshes, options));
    const double score = distance_to_target(base_cv_l.back(), base_cv_m.back());
    base_tried.push_back(form_tried(base_candidates[k].name, {}, base_cv_l.back(),
                                    base_cv_m.back(), score, "light count"));
    if (k == 0 || score < best_score - 1e-12) {
      base_best = k;
      best_score = score;
    }
  }
  const ModelForm& base_form = base_candidates[base_best];
  // Intervals calibrated on the held-out scores of both hold-outs (cross_validation.h),
  // their coverage judged group by group with the scale calibrated without the group.
  const std::vector<std::string> base_labels_l = labels_of(base_lights);
  const std::vector<std::string> base_labels_m = labels_of(base_meshes);
  double base_scale = 1;
  {
    VariantModel m;
    m.variant = "frame.base";
    m.form = base_form.name;
    m.rationale = base_form.rationale;
    m.fit = fit(base_form, base_lights, options);
    m.cv_lights = base_cv_l[base_best];
    m.cv_meshes = base_cv_m[base_best];
    std::vector<double> scores = m.cv_lights.scores;
    append(scores, m.cv_meshes.scores);
    base_scale = conformal_scale(scores);
    m.fit.interval_scale = base_scale;
    for (const auto* labels : {&base_labels_l, &base_labels_m}) {
      auto rerun = [&](const std::string& g) {
        std::vector<double> sc =
            cross_validate(base_form, without(base_lights, *labels, g), options).scores;
        append(sc, cross_validate(base_form, without(base_meshes, *labels, g), options).scores);
        return sc;
      };
      calibrate_nested(labels == &base_labels_l ? m.cv_lights : m.cv_meshes, *labels, rerun);
    }
    m.candidates = static_cast<int>(base_candidates.size());
    m.forms_tried = base_tried;
    m.forms_tried[base_best] += " (chosen)";
    m.noise = noise_floor(base_list, true, repeats);
    m.worst = worst_rows(base_list, m.cv_lights, "by lights");
    for (auto& w : worst_rows(base_list, m.cv_meshes, "by mesh")) m.worst.push_back(w);
    m.by_group = {group_errors("frame.base", base_lights, m.cv_lights, "by lights"),
                  group_errors("frame.base", base_meshes, m.cv_meshes, "by mesh")};
    held_out_rows(m.held_out, base_list, base_lights, m.cv_lights, "lights");
    held_out_rows(m.held_out, base_list, base_meshes, m.cv_meshes, "mesh");
    out.variants["frame.base"] = m;
  }
  const FitResult& base_fit = out.variants.at("frame.base").fit;

  // 2. Every other variant: the increment over the base, judged by the composed frame. The
  // base refitted without each held-out group is shared by every form of every variant
  // (cross_validation.h, BaseFolds).
  BaseFolds folds_l, folds_m;
  for (const auto& [variant, list] : by_variant) {
    if (variant == "frame.base") continue;
    if (variant.rfind("physics.", 0) == 0 || variant.rfind("particles.", 0) == 0) {
      // Simulation rows are the subsystem's own cost per step (measure/sim_harness.h), not
      // frames: fitted alone (no base offset), held out by whole object or particle counts.
      const bool physics = variant.rfind("physics.", 0) == 0;
      std::vector<Observation> obs = observations(list, false);
      for (std::size_t i = 0; i < obs.size(); ++i) {
        const auto& c = list[i]->configuration;
        obs[i].group = physics ? "objects=" + std::to_string(c.objects)
                               : "particles=" + std::to_string(c.particles);
      }
      const std::vector<ModelForm> candidates = candidate_forms(variant);
      const FormChoice choice = choose_form(candidates, obs, options);
      if (choice.index < 0) continue;  // nothing could be fitted: the variant stays unmodelled
      const ModelForm& form = candidates[static_cast<std::size_t>(choice.index)];
      VariantModel m;
      for (std::size_t k = 0; k < candidates.size(); ++k) {
        const CvResult& r = choice.results[k];
        m.forms_tried.push_back(
            form_tried(candidates[k].name, {}, r, CvResult{},
                       r.predictions > 0 ? target_distance(r) : 1e300,
                       physics ? "object count" : "particle count") +
            (static_cast<int>(k) == choice.index ? " (chosen)" : ""));
      }
      m.variant = variant;
      m.form = form.name;
      m.rationale = form.rationale + " (per simulation step; held out by whole " +
                    (physics ? "object" : "particle") +
                    " counts, reported as the light-count hold-out)";
      m.fit = fit(form, obs, options);
      m.cv_lights = choice.results[static_cast<std::size_t>(choice.index)];
      m.fit.interval_scale = conformal_scale(m.cv_lights.scores);
      const std::vector<std::string> labels = labels_of(obs);
      calibrate_nested(m.cv_lights, labels, [&](const std::string& g) {
        return cross_validate(form, without(obs, labels, g), options).scores;
      });
      m.candidates = static_cast<int>(candidates.size());
      m.on_base = false;
      m.noise = noise_floor(list, false, repeats);
      m.worst = worst_rows(list, m.cv_lights, physics ? "by objects" : "by particles");
      m.by_group = {
          group_errors(variant, obs, m.cv_lights, physics ? "by objects" : "by particles")};
      held_out_rows(m.held_out, list, obs, m.cv_lights, physics ? "objects" : "particles");
      out.variants[variant] = std::move(m);
      continue;
    }
    std::vector<Observation> obs = observations(list, false);
    const std::vector<Observation> by_mesh = observations(list, true);
    const std::vector<ModelForm> candidates = candidate_forms(variant);
    // Each form as an increment over the whole base and, when both have per-light
    // per-pixel shading, as the variant's light passes instead of the base's
    // (VariantModel::replaces_base): held-out frames decide.
    const std::vector<std::string> light_shading = {"lights*pixels"};
    auto has_term = [](const ModelForm& f, const std::string& name) {
      return std::any_of(f.terms.begin(), f.terms.end(),
                         [&](const BasisTerm& t) { return t.name == name; });
    };
    int best = -1, best_tried = -1;
    std::vector<std::string> replaces;
    std::vector<std::string> tried;
    double best_variant_score = 0;
    CvResult best_lights, best_meshes;
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      std::vector<std::vector<std::string>> ways = {{}};
      if (has_term(candidates[k], light_shading[0]) && has_term(base_form, light_shading[0])) {
        ways.push_back(light_shading);
      }
      for (const std::vector<std::string>& way : ways) {
        CvResult a = cross_validate_on_base(candidates[k], obs, base_form, base_lights, options,
                                            base_scale, way, &folds_l);
        CvResult b = cross_validate_on_base(candidates[k], by_mesh, base_form, base_meshes,
                                            options, base_scale, way, &folds_m);
        const double score = distance_to_target(a, b);
        tried.push_back(form_tried(candidates[k].name, way, a, b, score, "light count"));
        if (best < 0 || score < best_variant_score - 1e-12) {
          best = static_cast<int>(k);
          best_tried = static_cast<int>(tried.size()) - 1;
          replaces = way;
          best_variant_score = score;
          best_lights = std::move(a);
          best_meshes = std::move(b);
        }
      }
    }
    const ModelForm& form = candidates[static_cast<std::size_t>(best)];
    const std::vector<std::string> labels_l = labels_of(obs), labels_m = labels_of(by_mesh);
    std::vector<double> scores = best_lights.scores;
    append(scores, best_meshes.scores);
    for (const auto* labels : {&labels_l, &labels_m}) {
      const auto& base_labels = labels == &labels_l ? base_labels_l : base_labels_m;
      auto rerun = [&](const std::string& g) {
        std::vector<double> sc =
            cross_validate_on_base(form, without(obs, *labels, g), base_form,
                                   without(base_lights, base_labels, g), options, base_scale,
                                   replaces)
                .scores;
        append(sc, cross_validate_on_base(form, without(by_mesh, *labels, g), base_form,
                                          without(base_meshes, base_labels, g), options,
                                          base_scale, replaces)
                       .scores);
        return sc;
      };
      calibrate_nested(labels == &labels_l ? best_lights : best_meshes, *labels, rerun);
    }
    const FitResult offset_base = without_terms(base_fit, replaces);
    for (Observation& o : obs) o.offset_ms = predict(offset_base, o).frame_ms;
    VariantModel m;
    m.variant = variant;
    m.form = form.name;
    m.rationale = form.rationale;
    m.fit = fit(form, obs, options);
    m.fit.interval_scale = conformal_scale(scores);
    m.cv_lights = std::move(best_lights);
    m.cv_meshes = std::move(best_meshes);
    m.candidates = static_cast<int>(candidates.size());
    m.forms_tried = std::move(tried);
    if (best_tried >= 0) m.forms_tried[static_cast<std::size_t>(best_tried)] += " (chosen)";
    m.on_base = true;
    m.replaces_base = replaces;
    m.noise = noise_floor(list, false, repeats);
    m.worst = worst_rows(list, m.cv_lights, "by lights");
    for (auto& w : worst_rows(list, m.cv_meshes, "by mesh")) m.worst.push_back(w);
    m.by_group = {group_errors(variant, obs, m.cv_lights, "by lights")};
    if (m.cv_meshes.predictions > 0) {
      m.by_group.push_back(group_errors(variant, by_mesh, m.cv_meshes, "by mesh"));
    }
    held_out_rows(m.held_out, list, obs, m.cv_lights, "lights");
    held_out_rows(m.held_out, list, by_mesh, m.cv_meshes, "mesh");
    out.variants[variant] = std::move(m);
  }

  // 3. Per subsystem, pooled over its variants.
  std::map<std::string, std::vector<const VariantModel*>> by_subsystem;
  for (const auto& [name, m] : out.variants) by_subsystem[subsystem_of(name)].push_back(&m);
  for (const auto& [subsystem, models] : by_subsystem) {
    SubsystemAccuracy a;
    a.subsystem = subsystem;
    std::vector<const CvResult*> lights, meshes;
    std::vector<const std::vector<const measure::FlatSummary*>*> lists;
    std::vector<const measure::FlatSummary*> list;
    for (const VariantModel* m : models) {
      a.variants.push_back(m->variant);
      lights.push_back(&m->cv_lights);
      meshes.push_back(&m->cv_meshes);
      const auto& l = by_variant.at(m->variant);
      lists.push_back(&l);
      list.insert(list.end(), l.begin(), l.end());
    }
    a.lights = pool(lights, lists);
    a.meshes = pool(meshes, lists);
    a.noise = noise_floor(list, subsystem == "frame", repeats);
    for (const auto& [how, errors] : pooled_groups[subsystem]) {
      a.by_group.push_back(format_groups(errors, how));
    }
    out.subsystems[subsystem] = std::move(a);
  }

  // 4. Composition. A software rasteriser (llvmpipe, softpipe) runs the "GPU" side on the
  // same cores as the CPU side, so nothing overlaps: parts add up. Elsewhere a pipelined
  // maximum is possible, and only separate pass timings could tell.
  const bool software = renderer.find("llvmpipe") != std::string::npos ||
                        renderer.find("softpipe") != std::string::npos || renderer.empty();
  out.composition = software ? "sum" : "sum (assumed)";
  {
    std::vector<const CvResult*> composed;
    std::vector<const std::vector<const measure::FlatSummary*>*> lists;
    for (const auto& [name, m] : out.variants) {
      if (!m.on_base) continue;
      composed.push_back(&m.cv_lights);
      lists.push_back(&by_variant.at(name));
    }
    const HeldOut h = pool(composed, lists);
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "%s on %d cores: %s; composed frames (base + increment, summed) predict %d "
                  "held-out full-frame rows with median %.1f%%, p95 %.1f%%; %d per-pass "
                  "timings in the data%s",
                  renderer.empty() ? "no GL" : renderer.c_str(), cores,
                  software ? "GL runs on the CPU cores, nothing overlaps, parts add up"
                           : "a separate GPU could overlap the CPU side (not measured)",
                  h.predictions, 100 * h.median_abs_rel_error, 100 * h.p95_abs_rel_error,
                  timed_passes, timed_passes == 0 ? " (no measured split)" : "");
    out.composition_evidence = buf;
  }
  out.created_at = measure::utc_now_iso8601();
  return out;
}

void write_models_file(const ModelsFile& models, const std::string& path) {
  Json variants = Json::object();
  for (const auto& [name, m] : models.variants) {
    Json terms = Json::array();
    for (std::size_t k = 0; k < m.fit.terms.size(); ++k) {
      Json term = {{"term", m.fit.terms[k].name}, {"ms_per_unit", m.fit.theta[k]}};
      // The term's values over the rows fitted: how far a prediction extrapolates.
      if (m.fit.term_min.size() == m.fit.terms.size()) term["fitted_range"] = {m.fit.term_min[k], m.fit.term_max[k]};
      terms.push_back(std::move(term));
    }
    variants[name] = {
        {"form", m.form},
        {"rationale", m.rationale},
        {"status", m.fit.status == FitResult::Status::kOk        ? "ok"
                   : m.fit.status == FitResult::Status::kReduced ? "reduced"
                                                                 : "refused"},
        {"terms", terms},
        {"covariance", m.fit.covariance},
        {"residual_scale", m.fit.residual_scale},
        {"degrees_of_freedom", m.fit.degrees_of_freedom},
        {"relative_floor", m.fit.relative_floor},
        {"interval_scale", m.fit.interval_scale},
        {"rows_used", m.fit.rows_used},
        {"notes", m.fit.notes},
        {"candidates", m.candidates},
        {"forms_tried", m.forms_tried},
        {"cv_lights", cv_json(m.cv_lights)},
        {"cv_meshes", cv_json(m.cv_meshes)},
        {"heldout_errors_of", m.on_base ? "composed frame (frame.base + increment)" : "frame"},
        {"on_base", m.on_base},
        {"replaces_base", m.replaces_base},
        {"noise_floor", noise_json(m.noise)},
        {"worst_heldout", m.worst},
        {"heldout_by_group", m.by_group},
    };
  }
  Json subsystems = Json::object();
  for (const auto& [name, a] : models.subsystems) {
    subsystems[name] = {{"variants", a.variants},
                        {"heldout_lights", held_out_json(a.lights)},
                        {"heldout_meshes", held_out_json(a.meshes)},
                        {"noise_floor", noise_json(a.noise)},
                        {"heldout_by_group", a.by_group}};
  }
  const Json doc = {{"format", "frameplan-models"},
                    {"version", 1},
                    {"machine_key", models.machine_key},
                    {"machine", models.machine},
                    {"cpu_model", models.cpu_model},
                    {"cores", models.cores},
                    {"lp_num_threads", models.lp_num_threads},
                    {"core_pinning", models.core_pinning},
                    {"heap", models.heap},
                    {"source", models.source},
                    {"source_rows", models.source_rows},
                    {"calibrated_from", models.calibrated_from},
                    {"calibration", models.calibration},
                    {"created_at", models.created_at},
                    {"git_revision", models.git_revision},
                    {"targets",
                     {{"median_abs_rel_error", 0.05},
                      {"p95_abs_rel_error", 0.15},
                      {"composed_median_abs_rel_error", 0.08}}},
                    {"anchors",
                     {{"gamorra_mean_abs_rel_error", 0.0945},
                      {"random_forest_rasterizer_counters_out_of_sample", 0.14}}},
                    {"composition", models.composition},
                    {"composition_evidence", models.composition_evidence},
                    {"subsystems", subsystems},
                    {"variants", variants}};
  const std::string tmp = path + ".partial-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp);
    if (!out) throw std::invalid_argument(path + ": cannot open for writing");
    out << doc.dump(2) << "\n";
    if (!out.flush()) {
      std::filesystem::remove(tmp);
      throw std::invalid_argument(path + ": error while writing");
    }
  }
  std::filesystem::rename(tmp, path);
}

ModelsFile read_models_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the models file for reading");
  Json doc;
  try {
    doc = Json::parse(in);
  } catch (const Json::exception& e) {
    throw std::invalid_argument(path + ": not valid JSON: " + e.what());
  }
  if (!doc.is_object() || doc.value("format", "") != "frameplan-models") {
    throw std::invalid_argument(path + ": format: expected \"frameplan-models\"");
  }
  ModelsFile m;
  std::string where;
  try {
    where = "machine_key";
    m.machine_key = doc.at("machine_key").get<std::string>();
    m.machine = doc.value("machine", "");
    where = "cpu_model";
    m.cpu_model = doc.value("cpu_model", "");
    where = "cores";
    m.cores = doc.value("cores", 0);
    if (m.cores < 0) throw std::invalid_argument("expected a core count of 0 or more");
    where = "lp_num_threads";
    m.lp_num_threads = doc.value("lp_num_threads", "");
    where = "core_pinning";
    m.core_pinning = doc.value("core_pinning", "");
    where = "heap";
    m.heap = doc.value("heap", "");
    if (!m.heap.empty() && m.heap != "resident") {
      throw std::invalid_argument("expected \"\" (the C library's default) or \"resident\"");
    }
    m.source = doc.value("source", "");
    m.source_rows = doc.value("source_rows", 0);
    where = "calibration";
    m.calibrated_from = doc.value("calibrated_from", "");
    m.calibration = doc.value("calibration", std::vector<std::string>{});
    m.created_at = doc.value("created_at", "");
    m.git_revision = doc.value("git_revision", "");
    where = "variants";
    for (const auto& [name, v] : doc.at("variants").items()) {
      where = "variants." + name;
      VariantModel vm;
      vm.variant = name;
      vm.form = v.at("form").get<std::string>();
      vm.rationale = v.value("rationale", "");
      const std::string status = v.at("status").get<std::string>();
      vm.fit.status = status == "ok"        ? FitResult::Status::kOk
                      : status == "reduced" ? FitResult::Status::kReduced
                                            : FitResult::Status::kRefused;
      for (const auto& t : v.at("terms")) {
        where = "variants." + name + ".terms";
        vm.fit.terms.push_back(parse_basis_term(t.at("term").get<std::string>()));
        const double theta = t.at("ms_per_unit").get<double>();
        if (!std::isfinite(theta) || theta < 0) {
          throw std::invalid_argument("expected a non-negative ms_per_unit");
        }
        vm.fit.theta.push_back(theta);
        if (t.contains("fitted_range")) {
          const auto range = t.at("fitted_range").get<std::vector<double>>();
          if (range.size() != 2 || !std::isfinite(range[0]) || !std::isfinite(range[1]) || range[0] > range[1]) {
            throw std::invalid_argument("fitted_range: expected [smallest, largest] value of the term");
          }
          vm.fit.term_min.push_back(range[0]);
          vm.fit.term_max.push_back(range[1]);
        }
      }
      // Recorded for every term or not at all (files written before).
      if (vm.fit.term_min.size() != vm.fit.terms.size()) {
        vm.fit.term_min.clear();
        vm.fit.term_max.clear();
      }
      where = "variants." + name + ".covariance";
      vm.fit.covariance = v.at("covariance").get<std::vector<double>>();
      if (vm.fit.covariance.size() != vm.fit.terms.size() * vm.fit.terms.size()) {
        throw std::invalid_argument("expected terms x terms numbers");
      }
      where = "variants." + name;
      vm.fit.residual_scale = v.at("residual_scale").get<double>();
      vm.fit.degrees_of_freedom = v.at("degrees_of_freedom").get<int>();
      vm.fit.relative_floor = v.at("relative_floor").get<double>();
      vm.fit.interval_scale = v.value("interval_scale", 1.0);
      if (!std::isfinite(vm.fit.interval_scale) || vm.fit.interval_scale < 0) {
        throw std::invalid_argument("interval_scale: expected a non-negative number");
      }
      vm.fit.rows_used = v.value("rows_used", 0);
      vm.fit.notes = v.value("notes", std::vector<std::string>{});
      vm.candidates = v.value("candidates", 0);
      where = "variants." + name + ".forms_tried";
      vm.forms_tried = v.value("forms_tried", std::vector<std::string>{});
      where = "variants." + name;
      if (v.contains("cv_lights")) vm.cv_lights = cv_from(v["cv_lights"]);
      if (v.contains("cv_meshes")) vm.cv_meshes = cv_from(v["cv_meshes"]);
      vm.on_base = v.value("on_base", false);
      where = "variants." + name + ".replaces_base";
      vm.replaces_base = v.value("replaces_base", std::vector<std::string>{});
      if (v.contains("noise_floor")) vm.noise = noise_from(v["noise_floor"]);
      vm.worst = v.value("worst_heldout", std::vector<std::string>{});
      vm.by_group = v.value("heldout_by_group", std::vector<std::string>{});
      m.variants[name] = std::move(vm);
    }
    m.composition = doc.value("composition", "sum");
    m.composition_evidence = doc.value("composition_evidence", "");
    if (doc.contains("subsystems")) {
      for (const auto& [name, a] : doc["subsystems"].items()) {
        where = "subsystems." + name;
        SubsystemAccuracy s;
        s.subsystem = name;
        s.variants = a.at("variants").get<std::vector<std::string>>();
        s.lights = held_out_from(a.at("heldout_lights"));
        s.meshes = held_out_from(a.at("heldout_meshes"));
        s.noise = noise_from(a.at("noise_floor"));
        s.by_group = a.value("heldout_by_group", std::vector<std::string>{});
        m.subsystems[name] = std::move(s);
      }
    }
  } catch (const std::exception& e) {
    throw std::invalid_argument(path + ": " + where + ": " + e.what());
  }
  return m;
}

void record_machine(ModelsFile& models, const measure::MachineInfo& m) {
  models.machine = m.cpu_model + ", " + std::to_string(m.cores) + " cores, " +
                   (m.renderer.empty() ? "no GL" : m.renderer) +
                   (m.lp_num_threads.empty() ? std::string() : ", LP_NUM_THREADS=" + m.lp_num_threads) +
                   (m.heap.empty() ? std::string() : ", heap " + m.heap);
  models.lp_num_threads = m.lp_num_threads;
  models.heap = m.heap;
  models.cpu_model = m.cpu_model;
  models.cores = m.cores;
  models.core_pinning = m.core_pinning;
}

std::vector<std::string> machine_differences(const ModelsFile& models,
                                             const measure::MachineInfo& here) {
  std::vector<std::string> out;
  const std::string who = "the models (machine " + models.machine_key + ")";
  if (!models.cpu_model.empty() && models.cpu_model != here.cpu_model) {
    out.push_back(who + " were fitted on CPU \"" + models.cpu_model + "\", this machine's is \"" +
                  here.cpu_model + "\": their times are that CPU's (frameplan bench and fit "
                  "make this machine's)");
  }
  if (models.cores > 0 && here.cores > 0 && models.cores != here.cores) {
    out.push_back(who + " were fitted on " + std::to_string(models.cores) +
                  " cores, this machine has " + std::to_string(here.cores));
  }
  return out;
}

}  // namespace frameplan::model
