#include "frameplan/measure/timeline.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "frameplan/scene/scene_json.h"

namespace frameplan::measure {
namespace {

using Json = nlohmann::json;
using scene::SpecError;

struct Reader {
  const std::string& source;

  int whole(const Json& j, const std::string& path, int lo, int hi) const {
    if (!j.is_number_integer() && !(j.is_number_float() && std::floor(j.get<double>()) == j.get<double>())) {
      throw SpecError(source, path, "expected a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    const double v = j.get<double>();
    if (v < lo || v > hi) {
      throw SpecError(source, path,
                      "expected a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + j.dump());
    }
    return static_cast<int>(v);
  }
  double number(const Json& j, const std::string& path) const {
    if (!j.is_number() || !std::isfinite(j.get<double>())) throw SpecError(source, path, "expected a finite number");
    return j.get<double>();
  }
  scene::Vec3 vec3(const Json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 3) throw SpecError(source, path, "expected [x, y, z] (three numbers)");
    return {number(j[0], path + "[0]"), number(j[1], path + "[1]"), number(j[2], path + "[2]")};
  }
  void only_keys(const Json& j, const std::string& path, std::initializer_list<const char*> keys) const {
    if (!j.is_object()) throw SpecError(source, path, "expected an object");
    for (const auto& [k, v] : j.items()) {
      bool known = false;
      for (const char* key : keys) known = known || k == key;
      if (!known) {
        std::string list;
        for (const char* key : keys) list += std::string(list.empty() ? "" : ", ") + key;
        throw SpecError(source, path + "." + k, "unknown key (expected one of: " + list + ")");
      }
    }
  }
};

constexpr TimelineChange kChanges[] = {
    TimelineChange::kAddLights,      TimelineChange::kRemoveLights, TimelineChange::kAddObjects,
    TimelineChange::kRemoveObjects,  TimelineChange::kCasterDistance, TimelineChange::kMoveObject,
    TimelineChange::kMoveLight,      TimelineChange::kCameraPath,
};

// Re-reads the spec through the scene reader, so every step's scene meets the same checks
// as a scene file; errors are reported at the step's change.
scene::SceneSpec checked(const scene::SceneSpec& spec, const std::string& source, const std::string& path) {
  try {
    return scene::parse_scene(scene::to_json_text(spec), source);
  } catch (const SpecError& e) {
    throw SpecError(source, path, "the scene after this change is invalid: " + e.json_path() + ": " + e.expected());
  }
}

}  // namespace

const char* timeline_change_name(TimelineChange change) {
  switch (change) {
    case TimelineChange::kHold: return "hold";
    case TimelineChange::kAddLights: return "add_lights";
    case TimelineChange::kRemoveLights: return "remove_lights";
    case TimelineChange::kAddObjects: return "add_objects";
    case TimelineChange::kRemoveObjects: return "remove_objects";
    case TimelineChange::kCasterDistance: return "caster_distance";
    case TimelineChange::kMoveObject: return "move_object";
    case TimelineChange::kMoveLight: return "move_light";
    case TimelineChange::kCameraPath: return "camera_path";
  }
  return "?";
}

bool is_structural(TimelineChange change) {
  return change != TimelineChange::kHold && change != TimelineChange::kMoveLight &&
         change != TimelineChange::kCameraPath;
}

std::int64_t Timeline::total_frames() const {
  std::int64_t n = 0;
  for (const TimelineStep& s : steps) n += s.frames;
  return n;
}

Timeline parse_timeline(const std::string& json_text, const std::string& source) {
  Json doc;
  try {
    doc = Json::parse(json_text);
  } catch (const Json::exception& e) {
    throw SpecError(source, "", std::string("not valid JSON: ") + e.what());
  }
  const Reader r{source};
  r.only_keys(doc, "", {"name", "about", "base", "warmup_frames", "window_frames", "steps"});
  Timeline t;
  t.file = source;
  if (!doc.contains("name") || !doc["name"].is_string() || doc["name"].get<std::string>().empty()) {
    throw SpecError(source, "name", "expected a non-empty string");
  }
  t.name = doc["name"].get<std::string>();
  if (doc.contains("about")) {
    if (!doc["about"].is_string()) throw SpecError(source, "about", "expected a string");
    t.about = doc["about"].get<std::string>();
  }
  if (doc.contains("warmup_frames")) t.warmup_frames = r.whole(doc["warmup_frames"], "warmup_frames", 0, 1000);
  if (doc.contains("window_frames")) t.window_frames = r.whole(doc["window_frames"], "window_frames", 1, 100000);
  const Json base = doc.contains("base") ? doc["base"] : Json::object();
  if (!base.is_object()) throw SpecError(source, "base", "expected an object of scene-spec keys");
  scene::SceneSpec spec;
  try {
    spec = scene::parse_scene(base.dump(), source);
  } catch (const SpecError& e) {
    throw SpecError(source, "base" + (e.json_path().empty() ? "" : "." + e.json_path()), e.expected());
  }
  if (!doc.contains("steps") || !doc["steps"].is_array() || doc["steps"].empty()) {
    throw SpecError(source, "steps", "expected a non-empty array of steps");
  }
  const Json& steps = doc["steps"];
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const std::string p = "steps[" + std::to_string(i) + "]";
    const Json& st = steps[i];
    r.only_keys(st, p, {"frames", "label", "add_lights", "remove_lights", "add_objects", "remove_objects",
                        "caster_distance", "move_object", "move_light", "camera_path"});
    TimelineStep step;
    step.json_path = p;
    if (!st.contains("frames")) throw SpecError(source, p + ".frames", "expected a key \"frames\" (how long the step lasts)");
    step.frames = r.whole(st["frames"], p + ".frames", 1, 1000000);
    if (st.contains("label")) {
      if (!st["label"].is_string()) throw SpecError(source, p + ".label", "expected a string");
      step.label = st["label"].get<std::string>();
    }
    for (TimelineChange c : kChanges) {
      if (!st.contains(timeline_change_name(c))) continue;
      if (step.change != TimelineChange::kHold) {
        throw SpecError(source, p + "." + timeline_change_name(c),
                        std::string("one change per step (this step already has ") +
                            timeline_change_name(step.change) + ")");
      }
      step.change = c;
    }
    const std::string cp = p + "." + timeline_change_name(step.change);
    switch (step.change) {
      case TimelineChange::kHold: break;
      case TimelineChange::kAddLights:
      case TimelineChange::kRemoveLights: {
        const Json& j = st[timeline_change_name(step.change)];
        r.only_keys(j, cp, {"static", "dynamic"});
        const int s = j.contains("static") ? r.whole(j["static"], cp + ".static", 0, scene::kMaxLights) : 0;
        const int d = j.contains("dynamic") ? r.whole(j["dynamic"], cp + ".dynamic", 0, scene::kMaxLights) : 0;
        if (s + d == 0) throw SpecError(source, cp, "expected \"static\" and/or \"dynamic\" counts above 0");
        if (step.change == TimelineChange::kAddLights) {
          spec.static_lights += s;
          spec.dynamic_lights += d;
        } else {
          if (s > spec.static_lights) {
            throw SpecError(source, cp + ".static", "cannot remove " + std::to_string(s) + " static lights: there are " +
                                                        std::to_string(spec.static_lights));
          }
          if (d > spec.dynamic_lights) {
            throw SpecError(source, cp + ".dynamic", "cannot remove " + std::to_string(d) + " dynamic lights: there are " +
                                                         std::to_string(spec.dynamic_lights));
          }
          spec.static_lights -= s;
          spec.dynamic_lights -= d;
        }
        // Given positions belong to the first lights; keep only those that still exist.
        if (static_cast<int>(spec.light_positions.size()) > spec.lights()) {
          spec.light_positions.resize(static_cast<std::size_t>(spec.lights()));
        }
        break;
      }
      case TimelineChange::kAddObjects:
        spec.objects += r.whole(st["add_objects"], cp, 1, scene::kMaxObjects);
        break;
      case TimelineChange::kRemoveObjects: {
        const int n = r.whole(st["remove_objects"], cp, 1, scene::kMaxObjects);
        if (n > spec.objects) {
          throw SpecError(source, cp, "cannot remove " + std::to_string(n) + " objects: there are " +
                                          std::to_string(spec.objects));
        }
        spec.objects -= n;
        break;
      }
      case TimelineChange::kCasterDistance:
        spec.caster_distance = r.number(st["caster_distance"], cp);
        break;
      case TimelineChange::kMoveObject: {
        const Json& j = st["move_object"];
        r.only_keys(j, cp, {"to"});
        if (!j.contains("to")) throw SpecError(source, cp + ".to", "expected a key \"to\": [x, y, z]");
        spec.mesh_position = r.vec3(j["to"], cp + ".to");
        break;
      }
      case TimelineChange::kMoveLight: {
        const Json& j = st["move_light"];
        r.only_keys(j, cp, {"dynamic", "to"});
        if (!j.contains("dynamic")) {
          throw SpecError(source, cp + ".dynamic", "expected a key \"dynamic\": the index among the dynamic lights "
                                                   "(static lights do not move)");
        }
        if (spec.dynamic_lights == 0) throw SpecError(source, cp + ".dynamic", "there are no dynamic lights to move");
        step.light_move.dynamic_index = r.whole(j["dynamic"], cp + ".dynamic", 0, spec.dynamic_lights - 1);
        if (!j.contains("to")) throw SpecError(source, cp + ".to", "expected a key \"to\": [x, y, z]");
        step.light_move.to = r.vec3(j["to"], cp + ".to");
        const double half = 0.5 * spec.room_size;
        for (int k = 0; k < 3; ++k) {
          if (std::fabs(step.light_move.to[static_cast<std::size_t>(k)]) > half) {
            throw SpecError(source, cp + ".to[" + std::to_string(k) + "]",
                            "expected a point inside the room (|coordinate| <= " + std::to_string(half) + ")");
          }
        }
        break;
      }
      case TimelineChange::kCameraPath: {
        const Json& j = st["camera_path"];
        if (!j.is_array() || j.empty()) throw SpecError(source, cp, "expected a non-empty array of keyframes");
        for (std::size_t k = 0; k < j.size(); ++k) {
          const std::string kp = cp + "[" + std::to_string(k) + "]";
          r.only_keys(j[k], kp, {"frame", "position", "target", "fov_deg"});
          CameraKeyframe key;
          if (!j[k].contains("frame")) throw SpecError(source, kp + ".frame", "expected a key \"frame\"");
          key.frame = r.whole(j[k]["frame"], kp + ".frame", 0, step.frames - 1);
          if (!step.camera_path.empty() && key.frame <= step.camera_path.back().frame) {
            throw SpecError(source, kp + ".frame", "expected frames in increasing order (after " +
                                                       std::to_string(step.camera_path.back().frame) + ")");
          }
          if (!j[k].contains("position")) throw SpecError(source, kp + ".position", "expected a key \"position\"");
          if (!j[k].contains("target")) throw SpecError(source, kp + ".target", "expected a key \"target\"");
          key.position = r.vec3(j[k]["position"], kp + ".position");
          key.target = r.vec3(j[k]["target"], kp + ".target");
          if (key.position == key.target) throw SpecError(source, kp + ".target", "expected a target apart from the position");
          if (j[k].contains("fov_deg")) {
            key.fov_deg = r.number(j[k]["fov_deg"], kp + ".fov_deg");
            if (key.fov_deg <= 1 || key.fov_deg >= 179) throw SpecError(source, kp + ".fov_deg", "expected degrees in (1, 179)");
          }
          step.camera_path.push_back(key);
        }
        break;
      }
    }
    step.spec = is_structural(step.change) ? checked(spec, source, cp) : spec;
    spec = step.spec;
    t.steps.push_back(std::move(step));
  }
  return t;
}

Timeline load_timeline(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SpecError(path, "", "cannot open the timeline file for reading");
  std::stringstream text;
  text << in.rdbuf();
  return parse_timeline(text.str(), path);
}

}  // namespace frameplan::measure
