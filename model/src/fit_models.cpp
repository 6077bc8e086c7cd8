// The fitting pipeline behind `frameplan fit`: a performance database's rows in, one cost
// model per variant out, each chosen among its candidate forms by held-out error, with its
// intervals calibrated and its accuracy pooled per subsystem (models_file.h: fit_models).
// The file format that stores the result is models_file.cpp's.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "fit_helpers.h"
#include "frameplan/model/model_forms.h"
#include "frameplan/model/models_file.h"
#include "frameplan/model/work_features.h"
#include "frameplan/scene/features.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::model {
namespace {

using Json = nlohmann::json;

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

using namespace fitting;

// A variant's increment over the base frame: the form chosen, every candidate tried, and
// the held-out results of the one chosen.
struct IncrementChoice {
  std::vector<ModelForm> candidates;
  int best = -1, best_tried = -1;
  std::vector<std::string> replaces;
  std::vector<std::string> tried;
  CvResult best_lights, best_meshes;
};

// fit_models, step by step: the rows kept, the base frame, every other variant (a
// simulation's own cost, or an increment over the base), the subsystems pooled, the
// composition judged.
class Pipeline {
 public:
  explicit Pipeline(const FitOptions& options) : options(options) {}

  ModelsFile run(const std::vector<measure::FlatSummary>& all_rows, const std::string& source,
                 const std::string& machine_key) {
    keep_rows(all_rows);
    choose_machine(source, machine_key);
    const std::map<std::string, Runs> runs = fastest_runs();
    group_by_variant(runs, source);
    fit_base();
    // Every other variant: the increment over the base, judged by the composed frame. The
    // base refitted without each held-out group is shared by every form of every variant
    // (cross_validation.h, BaseFolds).
    for (const auto& [variant, list] : by_variant) {
      if (variant == "frame.base") continue;
      if (variant.rfind("physics.", 0) == 0 || variant.rfind("particles.", 0) == 0) {
        fit_simulation(variant, list);
      } else {
        fit_increment(variant, list);
      }
    }
    pool_subsystems();
    judge_composition();
    out.created_at = measure::utc_now_iso8601();
    return std::move(out);
  }

 private:
  struct Runs {
    const measure::FlatSummary* fastest;
    double slowest_ms;
    int count;
  };

  void keep_rows(const std::vector<measure::FlatSummary>& all_rows) {
    // A row measured at a map size other than its algorithm's own belongs to the
    // accuracy-against-time series (measure::swept_map_size); no form has a map-size term.
    rows.reserve(all_rows.size());
    for (const measure::FlatSummary& r : all_rows) {
      if (!measure::swept_map_size(r.configuration)) rows.push_back(r);
    }
  }

  void choose_machine(const std::string& source, const std::string& machine_key) {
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
  }

  // By config_key.
  std::map<std::string, Runs> fastest_runs() {
    std::map<std::string, Runs> runs;
    // A configuration measured in several runs keeps its fastest median: a slow stretch of
    // the machine (seconds long, steady within a row, so the row's interval cannot see it)
    // only slows a row down and rarely hits two runs minutes apart. Undisturbed, the
    // fastest of two is low by about half a row's own spread
    // (data/perf/84017e46351272e3/README.md).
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
    for (const auto& [key, k] : runs) {
      const double best = k.fastest->summary.stats.median;
      if (k.count > 1 && best > 0) repeats[k.fastest] = (k.slowest_ms - best) / best;
    }
    return runs;
  }

  void group_by_variant(const std::map<std::string, Runs>& runs, const std::string& source) {
    for (const auto& r : rows) {
      if (r.machine_key != out.machine_key) continue;
      if ((r.summary.metric == "ambient_ms" || r.summary.metric == "lighting_ms" ||
           r.summary.metric == "shadow_ms") &&
          r.summary.stats.median > 0) {
        ++timed_passes;
      }
      if (r.summary.metric != "frame_ms") continue;
      if (!r.configuration.config_key.empty() &&
          runs.at(r.configuration.config_key).fastest != &r) {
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
  }

  // 1. The base frame.
  void fit_base() {
    const auto& base_list = by_variant.at("frame.base");
    base_lights = observations(base_list, false);
    base_meshes = observations(base_list, true);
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
    base_form = base_candidates[base_best];
    build_base_model(base_list, base_candidates, base_best, base_cv_l, base_cv_m, base_tried);
  }

  void build_base_model(const std::vector<const measure::FlatSummary*>& base_list,
                        const std::vector<ModelForm>& base_candidates, std::size_t base_best,
                        const std::vector<CvResult>& base_cv_l,
                        const std::vector<CvResult>& base_cv_m,
                        const std::vector<std::string>& base_tried) {
    // Intervals calibrated on the held-out scores of both hold-outs (cross_validation.h),
    // their coverage judged group by group with the scale calibrated without the group.
    base_labels_l = labels_of(base_lights);
    base_labels_m = labels_of(base_meshes);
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
  }

  // Simulation rows are the subsystem's own cost per step (measure/sim_harness.h), not
  // frames: fitted alone (no base offset), held out by whole object or particle counts.
  void fit_simulation(const std::string& variant,
                      const std::vector<const measure::FlatSummary*>& list) {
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
    if (choice.index < 0) return;  // nothing could be fitted: the variant stays unmodelled
    const ModelForm& form = candidates[static_cast<std::size_t>(choice.index)];
    VariantModel m;
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const CvResult& r = choice.results[k];
      m.forms_tried.push_back(form_tried(candidates[k].name, {}, r, CvResult{},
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
    m.by_group = {group_errors(variant, obs, m.cv_lights, physics ? "by objects" : "by particles")};
    held_out_rows(m.held_out, list, obs, m.cv_lights, physics ? "objects" : "particles");
    out.variants[variant] = std::move(m);
  }

  void fit_increment(const std::string& variant,
                     const std::vector<const measure::FlatSummary*>& list) {
    std::vector<Observation> obs = observations(list, false);
    const std::vector<Observation> by_mesh = observations(list, true);
    IncrementChoice choice = choose_increment(variant, obs, by_mesh);
    const std::vector<ModelForm>& candidates = choice.candidates;
    const int best = choice.best, best_tried = choice.best_tried;
    const std::vector<std::string>& replaces = choice.replaces;
    std::vector<std::string>& tried = choice.tried;
    CvResult& best_lights = choice.best_lights;
    CvResult& best_meshes = choice.best_meshes;
    const FitResult& base_fit = out.variants.at("frame.base").fit;
    const ModelForm& form = candidates[static_cast<std::size_t>(best)];
    const std::vector<std::string> labels_l = labels_of(obs), labels_m = labels_of(by_mesh);
    std::vector<double> scores = best_lights.scores;
    append(scores, best_meshes.scores);
    for (const auto* labels : {&labels_l, &labels_m}) {
      const auto& base_labels = labels == &labels_l ? base_labels_l : base_labels_m;
      auto rerun = [&](const std::string& g) {
        std::vector<double> sc = cross_validate_on_base(form, without(obs, *labels, g), base_form,
                                                        without(base_lights, base_labels, g),
                                                        options, base_scale, replaces)
                                     .scores;
        append(sc, cross_validate_on_base(form, without(by_mesh, *labels, g), base_form,
                                          without(base_meshes, base_labels, g), options, base_scale,
                                          replaces)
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

  IncrementChoice choose_increment(const std::string& variant, const std::vector<Observation>& obs,
                                   const std::vector<Observation>& by_mesh) {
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
        CvResult b = cross_validate_on_base(candidates[k], by_mesh, base_form, base_meshes, options,
                                            base_scale, way, &folds_m);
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
    return {candidates,
            best,
            best_tried,
            std::move(replaces),
            std::move(tried),
            std::move(best_lights),
            std::move(best_meshes)};
  }

  // 3. Per subsystem, pooled over its variants.
  void pool_subsystems() {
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
  }

  void judge_composition() {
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
  }

  std::string group_errors(const std::string& variant, const std::vector<Observation>& obs,
                           const CvResult& cv, const std::string& how) {
    GroupErrors errors;
    for (std::size_t k = 0; k < cv.abs_rel_errors.size(); ++k) {
      errors[obs[cv.row_index[k]].group].push_back(cv.abs_rel_errors[k]);
    }
    GroupErrors& pool = pooled_groups[subsystem_of(variant)][how];
    for (const auto& [g, e] : errors) pool[g].insert(pool[g].end(), e.begin(), e.end());
    return format_groups(errors, how);
  }

  const FitOptions& options;
  std::vector<measure::FlatSummary> rows;  // by_variant points into them
  ModelsFile out;
  RepeatSpread repeats;
  std::map<std::string, std::vector<const measure::FlatSummary*>> by_variant;
  std::string renderer;
  int cores = 0, timed_passes = 0;
  // Each variant's held-out errors pooled per subsystem, per hold-out ("by lights", ...).
  std::map<std::string, std::map<std::string, GroupErrors>> pooled_groups;
  // The base frame's rows, form, labels and interval scale, which every increment builds on.
  std::vector<Observation> base_lights, base_meshes;
  ModelForm base_form;
  std::vector<std::string> base_labels_l, base_labels_m;
  double base_scale = 1;
  BaseFolds folds_l, folds_m;
};

}  // namespace

ModelsFile fit_models(const std::vector<measure::FlatSummary>& all_rows, const std::string& source,
                      const std::string& machine_key, const FitOptions& options) {
  return Pipeline(options).run(all_rows, source, machine_key);
}

}  // namespace frameplan::model
