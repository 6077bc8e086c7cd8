#include "frameplan/validate/scenario.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "frameplan/scene/catalog.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::validate {
namespace {

using Json = nlohmann::json;
using scene::SpecError;

const Json& member(const Json& j, const char* key, const std::string& file,
                   const std::string& path) {
  if (!j.is_object() || !j.contains(key)) {
    throw SpecError(file, path, std::string("expected a key \"") + key + "\"");
  }
  return j[key];
}

std::string text(const Json& j, const std::string& file, const std::string& path) {
  if (!j.is_string()) throw SpecError(file, path, "expected a string");
  return j.get<std::string>();
}

}  // namespace

Scenario load_scenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SpecError(path, "", "cannot open the scenario file for reading");
  Json doc;
  try {
    doc = Json::parse(in);
  } catch (const Json::exception& e) {
    throw SpecError(path, "", std::string("not valid JSON: ") + e.what());
  }
  Scenario s;
  s.file = path;
  s.id = text(member(doc, "id", path, ""), path, "id");
  s.subsystem = text(member(doc, "subsystem", path, ""), path, "subsystem");
  const auto subsystem = scene::parse_subsystem(s.subsystem);
  if (!subsystem) throw SpecError(path, "subsystem", "unknown subsystem \"" + s.subsystem + "\"");
  const Json base = doc.contains("base") ? doc["base"] : Json::object();
  if (!base.is_object()) throw SpecError(path, "base", "expected an object of scene-spec keys");
  const Json& steps = member(doc, "steps", path, "");
  if (!steps.is_array() || steps.empty()) {
    throw SpecError(path, "steps", "expected a non-empty array of steps");
  }
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const std::string p = "steps[" + std::to_string(i) + "]";
    const Json& st = steps[i];
    ScenarioStep step;
    step.claim = text(member(st, "claim", path, p), path, p + ".claim");
    step.condition = st.value("condition", "");
    step.note = st.value("note", "");
    step.expected = text(member(st, "expected", path, p), path, p + ".expected");
    const bool has_device = scene::has_device(*subsystem);
    if (!scene::is_variant(*subsystem, has_device ? "cpu." + step.expected : step.expected)) {
      throw SpecError(path, p + ".expected",
                      "unknown " + s.subsystem + " variant \"" + step.expected + "\"");
    }
    Json merged = base;
    if (st.contains("scene")) {
      if (!st["scene"].is_object()) throw SpecError(path, p + ".scene", "expected an object");
      merged.merge_patch(st["scene"]);
    }
    try {
      step.spec = scene::parse_scene(merged.dump(), path);
    } catch (const SpecError& e) {
      throw SpecError(path, p + ".scene" + (e.json_path().empty() ? "" : "." + e.json_path()),
                      e.expected());
    }
    if (st.contains("thesis_facts")) {
      const Json& f = st["thesis_facts"];
      if (!f.is_object()) throw SpecError(path, p + ".thesis_facts", "expected an object");
      for (const auto& [k, v] : f.items()) {
        if (!v.is_number()) {
          throw SpecError(path, p + ".thesis_facts." + k, "expected a number");
        }
        step.thesis_facts[k] = v.get<double>();
      }
    }
    s.steps.push_back(std::move(step));
  }
  return s;
}

std::vector<Scenario> load_scenarios(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".json") files.push_back(e.path().string());
  }
  if (ec) throw SpecError(dir, "", "cannot read the scenario folder: " + ec.message());
  std::sort(files.begin(), files.end());
  std::vector<Scenario> out;
  for (const std::string& f : files) out.push_back(load_scenario(f));
  if (out.empty()) throw SpecError(dir, "", "no scenario files (*.json) in the folder");
  return out;
}

}  // namespace frameplan::validate
