// frameplan fit / predict / plan: cost models from the performance database, frame-time
// predictions with intervals, and what-if capacity planning.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cstdio>
#include <set>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.h"
#include "default_models.h"
#include "frameplan/measure/perf_db.h"
#include "frameplan/model/composition.h"
#include "frameplan/model/models_file.h"
#include "frameplan/scene/mesh_properties.h"
#include "frameplan/scene/scene_json.h"
#include "llvmpipe_env.h"

namespace frameplan::cli {
namespace {

using Json = nlohmann::json;

// Published anchors for cost-model accuracy: printed beside our held-out errors.
constexpr const char* kAnchors =
    "anchors: GAMORRA (regression over pipeline-stage workloads from microbenchmarks) 9.45% "
    "mean error; random forest over rasterizer counters 14% out of sample";

struct ModelOptions {
  std::string db, out, models, scene;  // models "": the file fitted on this machine (default_models.h)
  std::string residuals;  // fit: where to write every held-out prediction (CSV)
  std::string machine_key, composition = "sum";
  double target_fps = 60, gpu_speed = 1, cpu_speed = 1;
  bool json = false;
  bool all = false;  // plan: count limits for every variant, not only the planned ones
};

std::string percent(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f%%", 100 * v);
  return buf;
}

model::Composition composition_of(const std::string& s) {
  return s == "pipelined" ? model::Composition::kPipelined : model::Composition::kSum;
}

model::Scaling scaling_of(const ModelOptions& o) {
  model::Scaling s{o.gpu_speed, o.cpu_speed};
  if (const std::string problem = s.validate(); !problem.empty()) {
    throw std::invalid_argument(problem);
  }
  return s;
}

Json held_out_json(double median, double p95, double coverage, double coverage_raw, int n) {
  return {{"median_abs_rel_error", median},
          {"p95_abs_rel_error", p95},
          {"coverage90", coverage},
          {"coverage90_covariance_only", coverage_raw},
          {"predictions", n}};
}

Json held_out_json(const model::HeldOut& h) {
  Json j = held_out_json(h.median_abs_rel_error, h.p95_abs_rel_error, h.coverage90,
                         h.coverage90_raw, h.predictions);
  j["clean_predictions"] = h.clean_predictions;
  j["clean_median_abs_rel_error"] = h.clean_median_abs_rel_error;
  j["clean_p95_abs_rel_error"] = h.clean_p95_abs_rel_error;
  return j;
}

Json noise_json(const model::NoiseFloor& n) {
  Json j = {{"rows", n.rows},
            {"noisy_rows", n.noisy_rows},
            {"spread_median", n.spread_median},
            {"ci_half_median", n.ci_half_median}};
  if (n.twin_pairs > 0) {
    j["twin_pairs"] = n.twin_pairs;
    j["twin_median"] = n.twin_median;
    j["twin_p95"] = n.twin_p95;
  }
  if (n.repeated > 0) {
    j["repeated"] = n.repeated;
    j["repeat_median"] = n.repeat_median;
    j["repeat_p95"] = n.repeat_p95;
  }
  return j;
}

std::string held_out_text(double median, double p95, double coverage, double coverage_raw,
                          int predictions) {
  if (predictions == 0) return "n/a (a single group: nothing to hold out)";
  return "median " + percent(median) + ", p95 " + percent(p95) + ", 90% interval covers " +
         percent(coverage) + " (covariance alone " + percent(coverage_raw) + ")";
}

// Simulation rows (physics, particles) are held out by whole object or particle counts
// and are the subsystem's own step, not composed frames (models_file.cpp).
bool simulated(const std::string& name) {
  return name.rfind("physics", 0) == 0 || name.rfind("particles", 0) == 0;
}
const char* count_hold_out(const std::string& name) {
  if (name.rfind("physics", 0) == 0) return "by object count ";
  if (name.rfind("particles", 0) == 0) return "by particle count ";
  return "by light count ";
}

std::string noise_text(const model::NoiseFloor& n) {
  std::string s = "noise floor: MAD/median " + percent(n.spread_median) +
                  ", median's 95% half-width " + percent(n.ci_half_median) + ", " +
                  std::to_string(n.noisy_rows) + " of " + std::to_string(n.rows) +
                  " rows flagged noisy";
  if (n.twin_pairs > 0) {
    s += "; repeatability from " + std::to_string(n.twin_pairs) +
         " twin rows (same work measured twice) median " + percent(n.twin_median) + ", p95 " +
         percent(n.twin_p95);
  }
  if (n.repeated > 0) {
    s += "; " + std::to_string(n.repeated) +
         " rows measured in several runs (the fastest kept) disagree by median " +
         percent(n.repeat_median) + ", p95 " + percent(n.repeat_p95);
  }
  if (n.pinned_rows > 0) {
    s += "; " + std::to_string(n.pinned_rows) + " of " + std::to_string(n.rows) +
         " drawn pinned to the CPU with the fastest host probe";
  }
  return s;
}

// Every held-out prediction of every model's chosen form, one CSV row each (the signed
// error is (predicted - measured) / measured), written beside the target and renamed.
void write_residuals(const model::ModelsFile& models, const std::string& path) {
  const std::string partial = path + ".partial";
  {
    std::ofstream f(partial);
    f << "variant,hold_out,group,config_key,measured_ms,predicted_ms,base_ms,error,inside90\n";
    for (const auto& [name, m] : models.variants) {
      for (const model::HeldOutRow& r : m.held_out) {
        char nums[128];
        std::snprintf(nums, sizeof nums, "%.6f,%.6f,%.6f,%.5f,%d", r.measured_ms, r.predicted_ms,
                      r.base_ms,
                      (r.predicted_ms - r.measured_ms) / r.measured_ms, r.inside90 ? 1 : 0);
        f << name << ',' << r.hold_out << ',' << r.group << ",\"" << r.config_key << "\","
          << nums << '\n';
      }
    }
    f.flush();
    if (!f) {
      std::error_code ignored;
      std::filesystem::remove(partial, ignored);
      throw std::runtime_error(path + ": cannot write the residuals file");
    }
  }
  std::filesystem::rename(partial, path);
}

int run_fit(const ModelOptions& o) {
  if (!o.residuals.empty()) {
    // Refused before fitting, so a bad path does not leave a models file written and the
    // residuals missing.
    const std::filesystem::path dir = std::filesystem::path(o.residuals).parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir)) {
      throw std::invalid_argument("--residuals " + o.residuals + ": no such directory " +
                                  dir.string() + "; expected a path in an existing directory");
    }
  }
  const measure::PerfDb db = measure::PerfDb::open(o.db, measure::PerfDb::Mode::kReadOnly);
  model::ModelsFile models = model::fit_models(db.summaries(), o.db, o.machine_key);
  model::write_models_file(models, o.out);
  if (!o.residuals.empty()) write_residuals(models, o.residuals);
  Json doc = {{"out", o.out},
              {"source_rows", models.source_rows},
              {"targets", {{"median", 0.05}, {"p95", 0.15}, {"composed_median", 0.08}}},
              {"composition", models.composition},
              {"composition_evidence", models.composition_evidence},
              {"subsystems", Json::object()},
              {"variants", Json::object()}};
  if (!o.json) {
    std::cout << o.out << ": " << models.variants.size() << " variant models from "
              << models.source_rows << " summaries (" << models.machine << ")\n"
              << "held-out errors (whole light counts, then whole meshes, held out; a "
                 "variant's are of the composed frame, base + increment), target median <= "
                 "5%, p95 <= 15%, composed <= 8% median; 90% intervals calibrated on held-out "
                 "groups (coverage judged group by group, nested), beside the covariance "
                 "interval's own coverage\n";
  }
  for (const auto& [name, a] : models.subsystems) {
    doc["subsystems"][name] = {{"variants", a.variants},
                               {"heldout_errors_of", name == "frame" ? "frame" : "composed frame"},
                               {"heldout_lights", held_out_json(a.lights)},
                               {"heldout_meshes", held_out_json(a.meshes)},
                               {"noise_floor", noise_json(a.noise)},
                               {"heldout_by_group", a.by_group}};
    if (o.json) continue;
    std::cout << "subsystem " << name << " (" << a.variants.size() << " variant"
              << (a.variants.size() == 1 ? "" : "s") << ", " << a.lights.predictions
              << (name == "frame"   ? " rows"
                  : simulated(name) ? " rows, one step each"
                                    : " composed full frames")
              << "): " << count_hold_out(name)
              << held_out_text(a.lights.median_abs_rel_error, a.lights.p95_abs_rel_error,
                               a.lights.coverage90, a.lights.coverage90_raw, a.lights.predictions)
              << "; by mesh "
              << held_out_text(a.meshes.median_abs_rel_error, a.meshes.p95_abs_rel_error,
                               a.meshes.coverage90, a.meshes.coverage90_raw, a.meshes.predictions)
              << "\n  on the " << a.lights.clean_predictions
              << " rows not flagged noisy: " << count_hold_out(name) << "median "
              << percent(a.lights.clean_median_abs_rel_error) << ", p95 "
              << percent(a.lights.clean_p95_abs_rel_error);
    if (a.meshes.clean_predictions > 0) {
      std::cout << "; by mesh median " << percent(a.meshes.clean_median_abs_rel_error) << ", p95 "
                << percent(a.meshes.clean_p95_abs_rel_error);
    }
    std::cout << "\n  " << noise_text(a.noise) << "\n";
    for (const std::string& g : a.by_group) std::cout << "  each held out " << g << "\n";
  }
  for (const auto& [name, m] : models.variants) {
    doc["variants"][name] = {
        {"form", m.form},
        {"brief", m.fit.brief()},
        {"heldout_errors_of", m.on_base ? "composed frame" : "frame"},
        {"interval_scale", m.fit.interval_scale},
        {"heldout_lights", held_out_json(m.cv_lights.median_abs_rel_error,
                                         m.cv_lights.p95_abs_rel_error, m.cv_lights.coverage90,
                                         m.cv_lights.coverage90_raw, m.cv_lights.predictions)},
        {"heldout_meshes", held_out_json(m.cv_meshes.median_abs_rel_error,
                                         m.cv_meshes.p95_abs_rel_error, m.cv_meshes.coverage90,
                                         m.cv_meshes.coverage90_raw, m.cv_meshes.predictions)},
        {"noise_floor", noise_json(m.noise)},
        {"worst_heldout", m.worst},
        {"heldout_by_group", m.by_group},
        {"forms_tried", m.forms_tried}};
    if (o.json) continue;
    std::cout << "  " << name << " [" << m.form << "]" << (m.on_base ? " composed" : "") << ": "
              << count_hold_out(name)
              << held_out_text(m.cv_lights.median_abs_rel_error, m.cv_lights.p95_abs_rel_error,
                               m.cv_lights.coverage90, m.cv_lights.coverage90_raw,
                               m.cv_lights.predictions)
              << "; by mesh "
              << held_out_text(m.cv_meshes.median_abs_rel_error, m.cv_meshes.p95_abs_rel_error,
                               m.cv_meshes.coverage90, m.cv_meshes.coverage90_raw,
                               m.cv_meshes.predictions)
              << "\n    " << noise_text(m.noise) << "\n    " << m.fit.brief() << ", interval scale "
              << m.fit.interval_scale << "\n";
    for (const std::string& g : m.by_group) std::cout << "    each held out " << g << "\n";
    for (const std::string& w : m.worst) std::cout << "    worst " << w << "\n";
    for (const std::string& f : m.forms_tried) std::cout << "    tried " << f << "\n";
  }
  if (o.json) {
    doc["anchors"] = kAnchors;
    std::cout << doc.dump(2) << "\n";
  } else {
    std::cout << "composition: " << models.composition << " (" << models.composition_evidence
              << ")\n"
              << kAnchors << "\n";
  }
  return kExitOk;
}

Json prediction_json(const model::FramePrediction& p) {
  Json parts = Json::array();
  for (const auto& part : p.parts) {
    parts.push_back({{"variant", part.variant},
                     {"side", part.cpu_side ? "cpu" : "gpu"},
                     {"modelled", part.modelled},
                     {"ms", part.cost.frame_ms},
                     {"low_ms", part.cost.low_ms},
                     {"high_ms", part.cost.high_ms}});
  }
  return {
      {"frame_ms", p.frame_ms}, {"low_ms", p.low_ms}, {"high_ms", p.high_ms},      {"fps", p.fps},
      {"level", 0.90},          {"parts", parts},     {"unmodelled", p.unmodelled}};
}

void print_prediction(const model::FramePrediction& p) {
  std::printf("frame %.3f ms [%.3f, %.3f] (90%% interval), %.1f FPS\n", p.frame_ms, p.low_ms,
              p.high_ms, p.fps);
  for (const auto& part : p.parts) {
    if (part.modelled) {
      std::printf("  %-28s %s %8.3f ms [%.3f, %.3f]\n", part.variant.c_str(),
                  part.cpu_side ? "cpu" : "gpu", part.cost.frame_ms, part.cost.low_ms,
                  part.cost.high_ms);
    } else {
      std::printf("  %-28s     no model in the file: not counted\n", part.variant.c_str());
    }
  }
}

// A mesh whose index order makes llvmpipe shade its vertices again and again
// (scene/mesh_properties.h shaded_vertices) costs more than the models can say.
void note_mesh_order(const scene::SceneSpec& spec, std::ostream& log) {
  const scene::MeshProperties mesh = scene::mesh_properties_of(spec.mesh);
  if (!scene::shades_past_builtins(mesh)) return;
  const std::array<double, 2> range = scene::builtin_shaded_per_face();
  char text[400];
  std::snprintf(text, sizeof text,
                "note: %s: its index order makes llvmpipe shade %.2f vertices per triangle "
                "(the built-in meshes the models were fitted on: %.2f-%.2f); no form counts "
                "the re-shading, so its geometry's cost is under-predicted (a sphere with its "
                "triangles shuffled shaded 3.7x as many as in strip order, and its frames "
                "took 38%% longer with 8 lights' shadow maps)\n",
                spec.mesh.c_str(), mesh.shaded_vertices / static_cast<double>(mesh.faces),
                range[0], range[1]);
  log << text;
}

int run_predict(const ModelOptions& o) {
  const model::ModelsFile models = model::read_models_file(models_file_or_default(o.models, std::cerr));
  const scene::SceneSpec spec = scene::load_scene_file(o.scene);
  note_models_machine(models, std::cerr);
  note_mesh_order(spec, std::cerr);
  const auto p =
      model::predict_frame(models, spec, {}, composition_of(o.composition), scaling_of(o));
  if (o.json) {
    std::cout << prediction_json(p).dump(2) << "\n";
  } else {
    print_prediction(p);
    for (const auto& [s, c] : spec.effects) {
      if (c.automatic) {
        std::cout << "  (" << scene::subsystem_name(s)
                  << " is auto: not counted; `frameplan plan` chooses it)\n";
      }
    }
  }
  return kExitOk;
}

int run_plan(const ModelOptions& o) {
  if (!(o.target_fps > 0)) throw std::invalid_argument("--target-fps must be positive");
  const model::ModelsFile models = model::read_models_file(models_file_or_default(o.models, std::cerr));
  const scene::SceneSpec spec = scene::load_scene_file(o.scene);
  note_models_machine(models, std::cerr);
  note_mesh_order(spec, std::cerr);
  const model::Plan plan =
      model::plan_frame(models, spec, o.target_fps, composition_of(o.composition), scaling_of(o));
  Json subsystems = Json::array();
  for (const auto& s : plan.subsystems) {
    subsystems.push_back({{"subsystem", scene::subsystem_name(s.subsystem)},
                          {"variant", s.variant},
                          {"fits", s.fits},
                          {"fixed_by_spec", s.fixed_by_spec}});
  }
  // Count limits for the variants the plan chose (and the fixed ones), all with --all.
  std::set<std::string> planned = {"frame.base"};
  for (const auto& s : plan.subsystems) {
    if (!s.variant.empty()) planned.insert(scene::qualified_name(s.subsystem, s.variant));
  }
  std::vector<model::CapacityLimit> shown;
  for (const auto& l : plan.limits) {
    if (o.all || planned.count(l.variant) != 0) shown.push_back(l);
  }
  Json remedies = Json::array();
  for (const auto& r : plan.remedies) {
    remedies.push_back({{"kind", r.kind}, {"change", r.change}, {"frame", prediction_json(r.frame)}});
  }
  Json limits = Json::array();
  for (const auto& l : shown) {
    limits.push_back({{"variant", l.variant},
                      {"quantity", l.quantity},
                      {"largest", l.largest},
                      {"at_spec_maximum", l.at_maximum}});
  }
  if (o.json) {
    std::cout << Json{{"target_fps", plan.target_fps},
                      {"budget_ms", plan.budget_ms},
                      {"gpu_speed", o.gpu_speed},
                      {"cpu_speed", o.cpu_speed},
                      {"subsystems", subsystems},
                      {"frame", prediction_json(plan.frame)},
                      {"meets_target", plan.frame.frame_ms <= plan.budget_ms},
                      {"what_would_fit", remedies},
                      {"limits", limits}}
                     .dump(2)
              << "\n";
    return kExitOk;
  }
  std::printf("target %.1f FPS (%.3f ms), GPU x%g, CPU x%g\n", plan.target_fps, plan.budget_ms,
              o.gpu_speed, o.cpu_speed);
  for (const auto& s : plan.subsystems) {
    std::printf("  %-13s %-16s %s\n", std::string(scene::subsystem_name(s.subsystem)).c_str(),
                s.variant.empty() ? "(no model)" : s.variant.c_str(),
                s.fixed_by_spec ? "fixed by the spec"
                : s.fits        ? "best quality that fits"
                                : "nothing fits: lowest");
  }
  print_prediction(plan.frame);
  if (!plan.remedies.empty()) {
    std::printf("nothing fits %.1f FPS as the scene stands; each of these would (predicted, 90%% interval):\n",
                plan.target_fps);
    for (const auto& r : plan.remedies) {
      std::printf("  %-15s %-34s %.3f ms [%.3f, %.3f], %.1f FPS\n", r.kind.c_str(), r.change.c_str(), r.frame.frame_ms,
                  r.frame.low_ms, r.frame.high_ms, r.frame.fps);
    }
  } else if (plan.frame.frame_ms > plan.budget_ms) {
    std::printf("nothing fits %.1f FPS, and no single change of resolution, subsystems, counts or speed does\n",
                plan.target_fps);
  }
  const bool none_fits = std::all_of(shown.begin(), shown.end(), [](const auto& l) { return l.largest < 0; });
  if (none_fits && !shown.empty()) {
    std::cout << "no light, object or particle count alone meets the target with these variants, not even 0\n";
    return kExitOk;
  }
  std::cout << "largest counts that still meet the target" << (o.all ? "" : " (the planned variants; --all for every one)")
            << ":\n";
  for (const auto& l : shown) {
    const std::string value = l.largest < 0 ? "none (even 0 misses)"
                              : l.at_maximum ? "no limit (fits at the spec's maximum, " +
                                                   std::to_string(l.largest) + ")"
                                             : std::to_string(l.largest);
    std::printf("  %-34s %-9s %s\n", l.variant.c_str(), l.quantity.c_str(), value.c_str());
  }
  return kExitOk;
}

void add_common(CLI::App* cmd, ModelOptions& o) {
  cmd->add_option("--models", o.models, "Models file (default: the one fitted on this machine, else data/models/default.json)");
  cmd->add_option("--scene", o.scene, "Scene spec JSON")->required();
  cmd->add_option("--composition", o.composition,
                  "How parts combine: sum (serialized) or pipelined (max of CPU and GPU)")
      ->check(CLI::IsMember({"sum", "pipelined"}))
      ->capture_default_str();
  cmd->add_option("--gpu-speed", o.gpu_speed, "What-if: GPU-side work this many times faster")
      ->capture_default_str();
  cmd->add_option("--cpu-speed", o.cpu_speed, "What-if: CPU-side work this many times faster")
      ->capture_default_str();
  cmd->add_flag("--json", o.json, "Print one JSON document on stdout");
}

}  // namespace

void add_model_commands(CLI::App& app, Action& action) {
  auto o = std::make_shared<ModelOptions>();
  CLI::App* fit = app.add_subcommand("fit", "Fit cost models to a performance database");
  fit->add_option("--db", o->db, "Performance database")->required();
  fit->add_option("--out", o->out, "Models file to write")->required();
  fit->add_option("--machine", o->machine_key, "Machine key, when the database holds several");
  fit->add_option("--residuals", o->residuals,
                  "Also write every held-out prediction of the chosen forms as CSV");
  fit->add_flag("--json", o->json, "Print one JSON document on stdout");
  fit->callback([o, &action] { action = [o] { return run_fit(*o); }; });

  CLI::App* predict = app.add_subcommand(
      "predict", "Predict a scene's frame time, FPS and interval from the models");
  add_common(predict, *o);
  predict->callback([o, &action] { action = [o] { return run_predict(*o); }; });

  CLI::App* plan = app.add_subcommand(
      "plan", "The best quality per subsystem that meets a frame rate, and capacity limits");
  add_common(plan, *o);
  plan->add_option("--target-fps", o->target_fps, "Frame rate to meet")->required();
  plan->add_flag("--all", o->all, "Count limits for every variant of every subsystem, not only the planned ones");
  plan->callback([o, &action] { action = [o] { return run_plan(*o); }; });
}

}  // namespace frameplan::cli
