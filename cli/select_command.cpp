// frameplan select --scene S [--kb DIR] [--facts name=value,...] [--explain] [--json]
// The knowledge bases of the subsystems the scene calls for with `auto`, evaluated on the
// scene's facts plus the load facts given on the command line: one selection per
// subsystem, with the runner-up and margin, and on request the full explanation.
#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.h"
#include "frameplan/fuzzy/selector.h"
#include "frameplan/scene/features.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::cli {
namespace {

struct SelectOptions {
  std::string scene;
  std::string kb_dir = FRAMEPLAN_DATA_DIR "/knowledge";
  std::string facts;
  bool explain = false;
  bool json = false;
  std::string device = "cpu";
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

std::string variant_id(scene::Subsystem s, const std::string& level, const std::string& device) {
  return scene::has_device(s) ? device + "." + level : level;
}

int run_select(const SelectOptions& o) {
  const scene::SceneSpec spec = scene::load_scene_file(o.scene);
  const scene::Features features = scene::features(spec);
  std::map<std::string, double> facts = features.facts();
  for (const auto& [k, v] : parse_facts(o.facts)) facts[k] = v;  // the flags win

  std::vector<std::string> automatic;
  for (const scene::ActiveSubsystem& a : features.active) {
    if (a.choice.automatic) automatic.emplace_back(scene::subsystem_name(a.subsystem));
  }
  fuzzy::Selector selector = fuzzy::Selector::load(o.kb_dir, automatic);

  nlohmann::json doc = {
      {"scene", o.scene}, {"facts", facts}, {"selections", nlohmann::json::array()}};
  std::ostringstream text;
  for (const scene::ActiveSubsystem& a : features.active) {
    const std::string name(scene::subsystem_name(a.subsystem));
    nlohmann::json row = {{"subsystem", name}};
    if (!a.choice.automatic) {
      row["variant"] = a.choice.variant;
      row["source"] = "spec";
      text << name << ": " << a.choice.variant << " (fixed by the spec)\n";
      doc["selections"].push_back(row);
      continue;
    }
    const fuzzy::SubsystemSelection s = selector.select(name, facts, o.explain);
    row["source"] = "selector";
    row["knowledge_base"] = s.file;
    if (s.variant.empty()) {
      row["variant"] = nullptr;
      row["no_rule_fired"] = true;
      text << name << ": no rule fired (the knowledge base leaves these facts uncovered)\n";
    } else {
      const std::string id = variant_id(a.subsystem, s.variant, o.device);
      row["variant"] = id;
      row["crisp"] = s.crisp;
      row["runner_up"] =
          s.runner_up.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.runner_up);
      row["margin"] = s.margin;
      text << name << ": " << id << "  (crisp " << s.crisp;
      if (!s.runner_up.empty()) text << ", runner-up " << s.runner_up << " by " << s.margin;
      text << ")\n";
    }
    if (!s.clamped_facts.empty()) row["clamped_facts"] = s.clamped_facts;
    if (o.explain) {
      row["explanation"] = nlohmann::json::parse(s.explanation.to_json());
      text << s.explanation.to_text() << "\n";
    }
    doc["selections"].push_back(row);
  }
  if (o.json) {
    std::cout << doc.dump(2) << "\n";
  } else {
    std::cout << text.str();
    if (features.active.empty()) std::cout << "(the scene calls for no subsystem)\n";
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
                  "Facts beside the scene's, name=value,... (gpu_load, cpu_load, cpu_can_help, "
                  "others_need_resources, higher_overburdens, smoothness_drop; "
                  "data/knowledge/README.md)");
  cmd->add_option("--device", o->device,
                  "Device for physics and particles (the thesis states no rule for it)")
      ->check(CLI::IsMember({"cpu", "gpu"}))
      ->capture_default_str();
  cmd->add_flag("--explain", o->explain, "Print each decision's explanation");
  cmd->add_flag("--json", o->json, "Print one JSON document on stdout");
  cmd->callback([o, &action] { action = [o] { return run_select(*o); }; });
}

}  // namespace frameplan::cli
