// frameplan select --scene S [--kb DIR] [--facts name=value,...] [--models M | --no-models]
//                  [--explain] [--json]
// The knowledge bases of the subsystems the scene calls for with `auto`, evaluated on a
// fact database (validate/decide.h): the facts given, the scene's, and the load facts
// predicted from the models with the selection in place. One selection per subsystem,
// with the runner-up and margin, each fact's value and source, and on request the full
// explanation.
#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.h"
#include "default_models.h"
#include "drift_json.h"
#include "frameplan/fuzzy/selector.h"
#include "frameplan/model/models_file.h"
#include "frameplan/render/platform.h"
#include "frameplan/scene/scene_json.h"
#include "frameplan/validate/decide.h"
#include "llvmpipe_env.h"

namespace frameplan::cli {
namespace {

struct SelectOptions {
  std::string scene;
  std::string kb_dir = FRAMEPLAN_DATA_DIR "/knowledge";
  std::string facts;
  bool explain = false;
  bool json = false;
  std::string device = "cpu";
  std::string models;  // "": the file fitted on this machine (default_models.h)
  bool models_given = false;
  bool no_models = false;
  bool measure = false;
  std::string platform = "osmesa";
};

// "a=1,b=2.5" -> map; throws std::invalid_argument naming the bad item.
std::map<std::string, double> parse_facts(const std::string& text) {
  std::map<std::string, double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw std::invalid_argument("--facts: \"" + item + "\": expected name=value");
    }
    const std::string name = item.substr(0, eq);
    const std::string value = item.substr(eq + 1);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || std::isnan(v)) {
      throw std::invalid_argument("--facts: " + name + ": expected a number, got \"" + value +
                                  "\"");
    }
    out[name] = v;
  }
  return out;
}

std::string number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

int run_select(const SelectOptions& given) {
  SelectOptions o = given;
  if (!o.measure && !o.no_models) o.models = models_file_or_default(o.models, std::cerr);
  const scene::SceneSpec spec = scene::load_scene_file(o.scene);
  validate::DecideOptions d;
  d.kb_dir = o.kb_dir;
  d.given = parse_facts(o.facts);
  d.device = o.device;
  d.explain = o.explain;
  d.measure = o.measure;
  d.platform = *render::parse_platform(o.platform);
  model::ModelsFile models;
  if (o.measure) {
    d.models_problem = "--measure renders the frames instead";
  } else if (o.no_models) {
    d.models_problem = "--no-models";
  } else {
    try {
      models = model::read_models_file(o.models);
      d.models = &models;
      d.models_file = o.models;
      note_models_machine(models, std::cerr);
    } catch (const std::invalid_argument& e) {
      if (o.models_given) throw;  // a file the user named must be readable
      d.models_problem = e.what();
    }
  }
  // Measured frames carry the machine's drift while they were measured: a ruler read before
  // and after them says how much.
  measure::HarnessOptions ruler_harness;
  ruler_harness.platform = d.platform;
  measure::Drift drift;
  if (o.measure) drift.before = measure::read_ruler(ruler_harness);
  const validate::Decision decision = validate::decide(spec, d);
  if (o.measure) drift.after = measure::read_ruler(ruler_harness);

  nlohmann::json doc = {{"scene", o.scene}, {"selections", nlohmann::json::array()}};
  std::ostringstream text;
  for (const validate::SubsystemDecision& sd : decision.subsystems) {
    nlohmann::json row = {{"subsystem", sd.subsystem}};
    if (sd.fixed) {
      row["variant"] = sd.variant;
      row["source"] = "spec";
      text << sd.subsystem << ": " << sd.variant << " (fixed by the spec)\n";
      doc["selections"].push_back(row);
      continue;
    }
    const fuzzy::SubsystemSelection& s = sd.selection;
    row["source"] = "selector";
    row["knowledge_base"] = s.file;
    if (sd.variant.empty()) {
      row["variant"] = nullptr;
      row["no_rule_fired"] = true;
      row["in_frame"] = sd.in_frame;
      text << sd.subsystem << ": no rule fired (the knowledge base leaves these facts uncovered; the frame "
           << "is predicted with " << sd.in_frame << ")\n";
    } else {
      row["variant"] = sd.variant;
      row["crisp"] = s.crisp;
      row["runner_up"] = s.runner_up.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.runner_up);
      row["margin"] = s.margin;
      if (!sd.rules_pick.empty()) {
        // Kept where the rules alternate: what they pick at its loads, and their margin.
        row["rules_pick"] = sd.rules_pick;
        text << sd.subsystem << ": " << sd.variant << "  (kept; at its loads the rules pick " << sd.rules_pick
             << ", crisp " << s.crisp << ")\n";
      } else {
        text << sd.subsystem << ": " << sd.variant << "  (crisp " << s.crisp;
        if (!s.runner_up.empty()) text << ", runner-up " << s.runner_up << " by " << s.margin;
        text << ")\n";
      }
    }
    nlohmann::json facts = nlohmann::json::object();
    for (const auto& [name, f] : sd.facts) {
      facts[name] = {{"value", f.value}, {"source", f.source}};
      if (!f.detail.empty()) facts[name]["detail"] = f.detail;
    }
    row["facts"] = facts;
    if (!s.clamped_facts.empty()) row["clamped_facts"] = s.clamped_facts;
    if (o.explain) {
      text << "  facts:\n";
      for (const auto& [name, f] : sd.facts) {
        text << "    " << name << " = " << number(f.value) << "  (" << f.source
             << (f.detail.empty() ? "" : ": " + f.detail) << ")\n";
      }
      row["explanation"] = nlohmann::json::parse(s.explanation.to_json());
      text << s.explanation.to_text() << "\n";
    }
    doc["selections"].push_back(row);
  }
  doc["evaluations"] = decision.evaluations;
  doc["settled"] = decision.settled;
  if (!decision.note.empty()) doc["note"] = decision.note;
  doc["models"] = d.models != nullptr ? nlohmann::json(o.models) : nlohmann::json(nullptr);
  doc["measured"] = o.measure;
  if (o.measure) doc["drift"] = drift_json(drift);
  if (decision.predicted_frame_ms) doc["predicted_frame_ms"] = *decision.predicted_frame_ms;
  if (o.json) {
    std::cout << doc.dump(2) << "\n";
  } else {
    std::cout << text.str();
    if (decision.subsystems.empty()) std::cout << "(the scene calls for no subsystem)\n";
    if ((d.models != nullptr || o.measure) && decision.evaluations > 1) {
      std::cout << "decided over " << (o.measure ? "measured frames" : "the models (" + o.models + ")") << " in "
                << decision.evaluations << " evaluations";
      if (decision.predicted_frame_ms) {
        std::cout << (o.measure ? "; measured frame " : "; predicted frame ") << number(*decision.predicted_frame_ms)
                  << " ms";
      }
      std::cout << "\n";
    }
    if (!decision.note.empty()) std::cout << "note: " << decision.note << "\n";
    if (o.measure) std::cout << drift.line() << "\n";
  }
  return kExitOk;
}

}  // namespace

void add_select_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<SelectOptions>();
  CLI::App* cmd = app.add_subcommand(
      "select",
      "Pick a variant per subsystem the scene leaves to `auto`, with the thesis's "
      "fuzzy knowledge bases");
  cmd->add_option("--scene", o->scene, "Scene spec JSON")->required();
  cmd->add_option("--kb", o->kb_dir, "Folder of <subsystem>.fcl knowledge bases")
      ->capture_default_str();
  cmd->add_option("--facts", o->facts,
                  "Facts that override every other source, name=value,... (the scene's, and "
                  "gpu_load, cpu_load, cpu_can_help, others_need_resources, higher_overburdens, "
                  "smoothness_drop; data/knowledge/README.md)");
  cmd->add_option("--models", o->models,
                  "Models file the load facts are predicted from (the frame with the selection "
                  "in place, settled over the models) (default: the one fitted on this machine, else data/models/default.json)")
      ->each([o](const std::string&) { o->models_given = true; });
  CLI::Option* models_option = cmd->get_option("--models");
  CLI::Option* no_models = cmd->add_flag("--no-models", o->no_models, "Load facts only from --facts")->excludes(models_option);
  cmd->add_flag("--measure", o->measure,
                "Load facts from frames rendered (and physics and particles stepped) with each selection "
                "in place, instead of the models")
      ->excludes(models_option)
      ->excludes(no_models);
  cmd->add_option("--platform", o->platform, "GL platform for --measure: osmesa or egl")
      ->check(CLI::IsMember({"osmesa", "egl"}))
      ->capture_default_str();
  cmd->add_option("--device", o->device,
                  "Device for physics and particles (the thesis states no rule for it)")
      ->check(CLI::IsMember({"cpu", "gpu"}))
      ->capture_default_str();
  cmd->add_flag("--explain", o->explain, "Print each decision's explanation");
  cmd->add_flag("--json", o->json, "Print one JSON document on stdout");
  cmd->callback([o, &action] { action = [o] { return run_select(*o); }; });
}

}  // namespace frameplan::cli
