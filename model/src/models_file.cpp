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
