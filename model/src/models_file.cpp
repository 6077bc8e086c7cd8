#include "frameplan/model/models_file.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "frameplan/model/model_forms.h"

namespace frameplan::model {
namespace {

using Json = nlohmann::json;

using FeatureKey = std::tuple<int, int, std::int64_t, int, int, std::int64_t>;

FeatureKey key_of(const measure::ConfigurationRow& c) {
  return {c.lights, c.dynamic_lights, c.polygons, c.objects, c.particles, c.pixels};
}

Json cv_json(const CvResult& r) {
  return {{"folds", r.folds},
          {"predictions", r.predictions},
          {"median_abs_rel_error", r.median_abs_rel_error},
          {"p95_abs_rel_error", r.p95_abs_rel_error},
          {"coverage90", r.coverage90}};
}

CvResult cv_from(const Json& j) {
  CvResult r;
  r.folds = j.at("folds").get<int>();
  r.predictions = j.at("predictions").get<int>();
  r.median_abs_rel_error = j.at("median_abs_rel_error").get<double>();
  r.p95_abs_rel_error = j.at("p95_abs_rel_error").get<double>();
  r.coverage90 = j.at("coverage90").get<double>();
  return r;
}

}  // namespace

Observation observation_of(const measure::ConfigurationRow& c) {
  Observation o;
  o[Feature::kLights] = c.lights;
  o[Feature::kDynamicLights] = c.dynamic_lights;
  o[Feature::kStaticLights] = c.lights - c.dynamic_lights;
  o[Feature::kPolygons] = static_cast<double>(c.polygons);
  o[Feature::kObjects] = c.objects;
  o[Feature::kParticles] = c.particles;
  o[Feature::kPixels] = static_cast<double>(c.pixels);
  return o;
}

ModelsFile fit_models(const std::vector<measure::FlatSummary>& rows, const std::string& source,
                      const std::string& machine_key, const FitOptions& options) {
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

  // The base frame per feature combination (the median over repeated runs' medians).
  std::map<FeatureKey, std::vector<double>> base;
  std::map<std::string, std::vector<const measure::FlatSummary*>> by_variant;
  for (const auto& r : rows) {
    if (r.summary.metric != "frame_ms" || r.machine_key != out.machine_key) continue;
    if (out.machine.empty()) {
      out.machine = r.machine.cpu_model + ", " + std::to_string(r.machine.cores) + " cores, " +
                    (r.machine.renderer.empty() ? "no GL" : r.machine.renderer);
      out.git_revision = r.run.git_revision;
    }
    ++out.source_rows;
    by_variant[r.configuration.variant].push_back(&r);
    if (r.configuration.variant == "frame.base") {
      base[key_of(r.configuration)].push_back(r.summary.stats.median);
    }
  }
  if (base.empty()) {
    throw std::invalid_argument(source +
                                ": no frame.base rows; the base frame is what every "
                                "variant's increment is measured against");
  }
  auto base_at = [&](const FeatureKey& k) -> double {
    auto it = base.find(k);
    if (it == base.end()) return NAN;
    std::vector<double> v = it->second;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };

  for (const auto& [variant, list] : by_variant) {
    std::vector<Observation> obs;
    for (const measure::FlatSummary* r : list) {
      Observation o = observation_of(r->configuration);
      const double sigma =
          1.4826 * r->summary.stats.mad /
          std::sqrt(std::max<double>(1, static_cast<double>(r->summary.stats.count)));
      if (variant == "frame.base") {
        o.frame_ms = r->summary.stats.median;
        o.sigma_ms = sigma;
      } else {
        // The increment; the base's own noise adds in quadrature (taken equal to ours).
        o.frame_ms = r->summary.stats.median - base_at(key_of(r->configuration));
        o.sigma_ms = sigma * std::sqrt(2.0);
      }
      o.group = "lights=" + std::to_string(r->configuration.lights);
      obs.push_back(o);
    }
    const std::vector<ModelForm> candidates = candidate_forms(variant);
    // Cross-validate by light count and by mesh (polygons per object), choose by the mean
    // of the two held-out medians.
    std::vector<Observation> by_mesh = obs;
    for (std::size_t i = 0; i < by_mesh.size(); ++i) {
      const auto& c = list[i]->configuration;
      by_mesh[i].group = "mesh=" + std::to_string(c.objects > 0 ? c.polygons / c.objects : 0);
    }
    int best = -1;
    double best_score = 0;
    CvResult best_lights, best_meshes;
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const CvResult a = cross_validate(candidates[k], obs, options);
      const CvResult b = cross_validate(candidates[k], by_mesh, options);
      const int parts = (a.predictions > 0) + (b.predictions > 0);
      const double score = parts == 0 ? 1e300
                                      : ((a.predictions > 0 ? a.median_abs_rel_error : 0) +
                                         (b.predictions > 0 ? b.median_abs_rel_error : 0)) /
                                            parts;
      if (best < 0 || score < best_score - 1e-12) {
        best = static_cast<int>(k);
        best_score = score;
        best_lights = a;
        best_meshes = b;
      }
    }
    VariantModel m;
    m.variant = variant;
    m.form = candidates[static_cast<std::size_t>(best)].name;
    m.rationale = candidates[static_cast<std::size_t>(best)].rationale;
    m.fit = fit(candidates[static_cast<std::size_t>(best)], obs, options);
    m.cv_lights = best_lights;
    m.cv_meshes = best_meshes;
    m.candidates = static_cast<int>(candidates.size());
    out.variants[variant] = m;
  }
  out.created_at = measure::utc_now_iso8601();
  return out;
}

void write_models_file(const ModelsFile& models, const std::string& path) {
  Json variants = Json::object();
  for (const auto& [name, m] : models.variants) {
    Json terms = Json::array();
    for (std::size_t k = 0; k < m.fit.terms.size(); ++k) {
      terms.push_back({{"term", m.fit.terms[k].name}, {"ms_per_unit", m.fit.theta[k]}});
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
        {"rows_used", m.fit.rows_used},
        {"notes", m.fit.notes},
        {"candidates", m.candidates},
        {"cv_lights", cv_json(m.cv_lights)},
        {"cv_meshes", cv_json(m.cv_meshes)},
    };
  }
  const Json doc = {{"format", "frameplan-models"},
                    {"version", 1},
                    {"machine_key", models.machine_key},
                    {"machine", models.machine},
                    {"source", models.source},
                    {"source_rows", models.source_rows},
                    {"created_at", models.created_at},
                    {"git_revision", models.git_revision},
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
    m.source = doc.value("source", "");
    m.source_rows = doc.value("source_rows", 0);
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
      vm.fit.rows_used = v.value("rows_used", 0);
      vm.fit.notes = v.value("notes", std::vector<std::string>{});
      vm.candidates = v.value("candidates", 0);
      if (v.contains("cv_lights")) vm.cv_lights = cv_from(v["cv_lights"]);
      if (v.contains("cv_meshes")) vm.cv_meshes = cv_from(v["cv_meshes"]);
      m.variants[name] = std::move(vm);
    }
  } catch (const std::exception& e) {
    throw std::invalid_argument(path + ": " + where + ": " + e.what());
  }
  return m;
}

}  // namespace frameplan::model
