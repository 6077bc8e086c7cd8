#include "frameplan/scene/scene_json.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <vector>

namespace frameplan::scene {

SpecError::SpecError(std::string source, std::string json_path, std::string expected)
    : std::invalid_argument(source + ": " + (json_path.empty() ? "" : json_path + ": ") + expected),
      source_(std::move(source)),
      json_path_(std::move(json_path)),
      expected_(std::move(expected)) {}

const BuiltinMesh* find_builtin_mesh(const std::string& name) {
  for (const BuiltinMesh& m : kBuiltinMeshes) {
    if (name == m.name) return &m;
  }
  return nullptr;
}

double SceneSpec::max_caster_distance() const { return std::max(90.0, 0.9 * room_size); }

namespace {

using Json = nlohmann::json;

std::string join_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string describe(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::boolean:
      return j.get<bool>() ? "true" : "false";
    case Json::value_t::string:
      return "the string " + j.dump();
    case Json::value_t::array:
      return "an array";
    case Json::value_t::object:
      return "an object";
    case Json::value_t::number_float: {
      const double v = j.get<double>();
      if (std::isnan(v)) return "NaN";
      if (std::isinf(v)) return v > 0 ? "infinity" : "-infinity";
      return j.dump();
    }
    default:
      return j.dump();
  }
}

// Walks one document, remembering the source for every error.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& expected) const {
    throw SpecError(source_, path, expected);
  }

  void expect_object(const Json& j, const std::string& path,
                     const std::set<std::string>& allowed) const {
    if (!j.is_object()) fail(path, "expected an object, got " + describe(j));
    for (const auto& [key, value] : j.items()) {
      if (allowed.count(key) == 0) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(join_path(path, key), "unknown key; expected one of: " + list);
      }
    }
  }

  double number(const Json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "expected a number, got " + describe(j));
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "expected a finite number, got " + describe(j));
    return v;
  }

  std::int64_t whole(const Json& j, const std::string& path, std::int64_t lo,
                     std::int64_t hi) const {
    const std::string range =
        "a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (!j.is_number_integer()) fail(path, "expected " + range + ", got " + describe(j));
    if (j.is_number_unsigned()) {
      const auto u = j.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(hi) || static_cast<std::int64_t>(u) < lo) {
        fail(path, "expected " + range + ", got " + describe(j));
      }
      return static_cast<std::int64_t>(u);
    }
    const auto v = j.get<std::int64_t>();
    if (v < lo || v > hi) {
      fail(path, "expected " + range + (v < 0 ? " (counts cannot be negative)" : "") + ", got " +
                     describe(j));
    }
    return v;
  }

  std::string string(const Json& j, const std::string& path) const {
    if (!j.is_string()) fail(path, "expected a string, got " + describe(j));
    return j.get<std::string>();
  }

  Vec3 vec3(const Json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 3) {
      fail(path, "expected an array of 3 numbers [x, y, z], got " + describe(j));
    }
    Vec3 v;
    for (std::size_t i = 0; i < 3; ++i) {
      v[i] = number(j[i], path + "[" + std::to_string(i) + "]");
    }
    return v;
  }

 private:
  std::string source_;
};

void check_inside_room(const Reader& r, const Vec3& p, double room_size, const std::string& path) {
  const double half = room_size / 2;
  for (std::size_t i = 0; i < 3; ++i) {
    if (p[i] < -half || p[i] > half) {
      std::ostringstream os;
      os << "expected a point inside the room (each coordinate in [" << -half << ", " << half
         << "]), got coordinate " << p[i];
      r.fail(path + "[" + std::to_string(i) + "]", os.str());
    }
  }
}

EffectChoice parse_effect(const Reader& r, Subsystem subsystem, const Json& j,
                          const std::string& path) {
  const std::string value = r.string(j, path);
  if (value == "auto") return EffectChoice{true, ""};
  if (!is_variant(subsystem, value)) {
    std::string list = "auto";
    for (std::string_view id : variant_ids(subsystem)) list += ", " + std::string(id);
    r.fail(path, "unknown variant \"" + value + "\" for " + std::string(subsystem_name(subsystem)) +
                     "; expected one of: " + list);
  }
  return EffectChoice{false, value};
}

// Line and column (1-based) of a byte offset, for parse errors.
std::string line_column(const std::string& text, std::size_t byte) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < text.size() && i + 1 < byte; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

Json parse_document(const std::string& text, const std::string& source) {
  // Duplicate keys are silently merged by most JSON readers; a spec with two
  // "lights" keys is a mistake worth naming, so the parser callback tracks keys per object.
  std::vector<std::set<std::string>> keys_stack;
  std::vector<std::string> path_stack;
  std::string duplicate;
  auto callback = [&](int /*depth*/, Json::parse_event_t event, Json& parsed) {
    switch (event) {
      case Json::parse_event_t::object_start:
        keys_stack.emplace_back();
        break;
      case Json::parse_event_t::object_end:
        if (!keys_stack.empty()) keys_stack.pop_back();
        break;
      case Json::parse_event_t::key: {
        const std::string key = parsed.get<std::string>();
        if (!keys_stack.empty() && !keys_stack.back().insert(key).second && duplicate.empty()) {
          duplicate = key;
        }
        break;
      }
      default:
        break;
    }
    return true;
  };
  Json doc;
  try {
    doc = Json::parse(text, callback, /*allow_exceptions=*/true, /*ignore_comments=*/false);
  } catch (const Json::parse_error& e) {
    std::string what = e.what();
    // nlohmann's message starts "[json.exception.parse_error.101] parse error at line ...";
    // keep the part after the first "]: " or the whole.
    const std::size_t colon = what.find(": ");
    const std::string detail = colon == std::string::npos ? what : what.substr(colon + 2);
    throw SpecError(source, "", "not valid JSON at " + line_column(text, e.byte) + ": " + detail);
  } catch (const Json::exception& e) {
    // A number literal too large for a double (e.g. 1e999): JSON has no NaN or infinity.
    std::string what = e.what();
    const std::size_t bracket = what.find("] ");
    throw SpecError(source, "",
                    "expected finite numbers: " +
                        (bracket == std::string::npos ? what : what.substr(bracket + 2)));
  }
  if (!duplicate.empty()) {
    throw SpecError(source, duplicate, "duplicate key; each key may appear once per object");
  }
  return doc;
}

}  // namespace

SceneSpec parse_scene(const std::string& text, const std::string& source,
                      const std::string& base_dir) {
  const Json doc = parse_document(text, source);
  Reader r(source);
  r.expect_object(doc, "",
                  {"resolution", "seed", "mesh", "objects", "lights", "caster_distance",
                   "particles", "budget_fps", "effects", "room_size", "camera", "mesh_position",
                   "shadow_map_size"});
  SceneSpec spec;

  if (doc.contains("room_size")) {
    spec.room_size = r.number(doc["room_size"], "room_size");
    if (spec.room_size < 1 || spec.room_size > 1e6) {
      r.fail("room_size",
             "expected an edge length in [1, 1000000] world units, got " + doc["room_size"].dump());
    }
  }
  if (doc.contains("resolution")) {
    const Json& res = doc["resolution"];
    if (!res.is_array() || res.size() != 2) {
      r.fail("resolution", "expected [width, height], got " + describe(res));
    }
    spec.width = static_cast<int>(r.whole(res[0], "resolution[0]", 1, kMaxResolution));
    spec.height = static_cast<int>(r.whole(res[1], "resolution[1]", 1, kMaxResolution));
  }
  if (doc.contains("seed")) {
    spec.seed = static_cast<std::uint64_t>(
        r.whole(doc["seed"], "seed", 0, std::numeric_limits<std::int64_t>::max()));
  }
  if (doc.contains("mesh")) {
    spec.mesh = r.string(doc["mesh"], "mesh");
    if (find_builtin_mesh(spec.mesh) == nullptr) {
      const bool looks_like_obj =
          spec.mesh.size() > 4 && spec.mesh.compare(spec.mesh.size() - 4, 4, ".obj") == 0;
      if (!looks_like_obj) {
        r.fail("mesh", "unknown mesh \"" + spec.mesh +
                           "\"; expected tiger, car, shapes, battleship or a path to an .obj file");
      }
      std::filesystem::path p(spec.mesh);
      if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
      if (!std::filesystem::is_regular_file(p)) {
        r.fail("mesh", "OBJ file \"" + p.string() + "\" does not exist");
      }
      spec.mesh = p.lexically_normal().string();
    }
  }
  if (doc.contains("objects")) {
    spec.objects = static_cast<int>(r.whole(doc["objects"], "objects", 0, kMaxObjects));
  }
  if (doc.contains("lights")) {
    const Json& lights = doc["lights"];
    r.expect_object(lights, "lights", {"static", "dynamic", "positions"});
    if (lights.contains("static")) {
      spec.static_lights =
          static_cast<int>(r.whole(lights["static"], "lights.static", 0, kMaxLights));
    }
    if (lights.contains("dynamic")) {
      spec.dynamic_lights =
          static_cast<int>(r.whole(lights["dynamic"], "lights.dynamic", 0, kMaxLights));
    }
    if (spec.lights() > kMaxLights) {
      r.fail("lights", "expected at most " + std::to_string(kMaxLights) + " lights in all, got " +
                           std::to_string(spec.lights()));
    }
    if (lights.contains("positions")) {
      const Json& pos = lights["positions"];
      if (!pos.is_array()) {
        r.fail("lights.positions", "expected an array of [x, y, z], got " + describe(pos));
      }
      if (static_cast<int>(pos.size()) > spec.lights()) {
        r.fail("lights.positions", "expected at most one position per light (" +
                                       std::to_string(spec.lights()) + "), got " +
                                       std::to_string(pos.size()));
      }
      for (std::size_t i = 0; i < pos.size(); ++i) {
        const std::string path = "lights.positions[" + std::to_string(i) + "]";
        spec.light_positions.push_back(r.vec3(pos[i], path));
        check_inside_room(r, spec.light_positions.back(), spec.room_size, path);
      }
    }
  }
  if (doc.contains("caster_distance")) {
    spec.caster_distance = r.number(doc["caster_distance"], "caster_distance");
    if (spec.caster_distance < 0 || spec.caster_distance > spec.max_caster_distance()) {
      std::ostringstream os;
      os << "expected a distance in [0, " << spec.max_caster_distance()
         << "] world units (the room's edge is " << spec.room_size << "), got "
         << doc["caster_distance"].dump();
      r.fail("caster_distance", os.str());
    }
  }
  if (doc.contains("particles")) {
    spec.particles = static_cast<int>(r.whole(doc["particles"], "particles", 0, kMaxParticles));
  }
  if (doc.contains("budget_fps")) {
    spec.budget_fps = r.number(doc["budget_fps"], "budget_fps");
    if (spec.budget_fps <= 0 || spec.budget_fps > 10000) {
      r.fail("budget_fps",
             "expected frames per second in (0, 10000], got " + doc["budget_fps"].dump());
    }
  }
  if (doc.contains("effects")) {
    const Json& effects = doc["effects"];
    if (!effects.is_object()) r.fail("effects", "expected an object, got " + describe(effects));
    for (const auto& [key, value] : effects.items()) {
      const std::string path = "effects." + key;
      const std::optional<Subsystem> s = parse_subsystem(key);
      if (!s) {
        r.fail(path,
               "unknown subsystem; expected one of: shadows, shading, illumination, "
               "reflection, physics, particles, post");
      }
      spec.effects[*s] = parse_effect(r, *s, value, path);
    }
  }
  if (doc.contains("camera")) {
    const Json& cam = doc["camera"];
    r.expect_object(cam, "camera", {"position", "target", "fov_deg"});
    CameraSpec camera;
    if (!cam.contains("position") || !cam.contains("target")) {
      r.fail("camera", "expected both \"position\" and \"target\"");
    }
    camera.position = r.vec3(cam["position"], "camera.position");
    camera.target = r.vec3(cam["target"], "camera.target");
    check_inside_room(r, camera.position, spec.room_size, "camera.position");
    if (camera.position == camera.target) {
      r.fail("camera.target", "expected a target different from the camera position");
    }
    if (cam.contains("fov_deg")) {
      camera.fov_deg = r.number(cam["fov_deg"], "camera.fov_deg");
      if (camera.fov_deg <= 0 || camera.fov_deg >= 180) {
        r.fail("camera.fov_deg",
               "expected a field of view in (0, 180) degrees, got " + cam["fov_deg"].dump());
      }
    }
    spec.camera = camera;
  }
  if (doc.contains("mesh_position")) {
    spec.mesh_position = r.vec3(doc["mesh_position"], "mesh_position");
    check_inside_room(r, *spec.mesh_position, spec.room_size, "mesh_position");
  }
  if (doc.contains("shadow_map_size")) {
    spec.shadow_map_size = static_cast<int>(
        r.whole(doc["shadow_map_size"], "shadow_map_size", kMinShadowMapSize, kMaxShadowMapSize));
  }
  return spec;
}

SceneSpec load_scene_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SpecError(path, "", "cannot open the file for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw SpecError(path, "", "error while reading the file");
  return parse_scene(text.str(), path, std::filesystem::path(path).parent_path().string());
}

std::string to_json_text(const SceneSpec& spec) {
  Json doc;
  doc["resolution"] = {spec.width, spec.height};
  doc["seed"] = spec.seed;
  doc["mesh"] = spec.mesh;
  doc["objects"] = spec.objects;
  doc["lights"] = {{"static", spec.static_lights}, {"dynamic", spec.dynamic_lights}};
  if (!spec.light_positions.empty()) {
    Json positions = Json::array();
    for (const Vec3& p : spec.light_positions) positions.push_back(p);
    doc["lights"]["positions"] = positions;
  }
  doc["caster_distance"] = spec.caster_distance;
  doc["particles"] = spec.particles;
  doc["budget_fps"] = spec.budget_fps;
  Json effects = Json::object();
  for (const auto& [subsystem, choice] : spec.effects) {
    effects[std::string(subsystem_name(subsystem))] = choice.automatic ? "auto" : choice.variant;
  }
  doc["effects"] = effects;
  doc["room_size"] = spec.room_size;
  if (spec.camera) {
    doc["camera"] = {{"position", spec.camera->position},
                     {"target", spec.camera->target},
                     {"fov_deg", spec.camera->fov_deg}};
  }
  if (spec.mesh_position) doc["mesh_position"] = *spec.mesh_position;
  if (spec.shadow_map_size) doc["shadow_map_size"] = *spec.shadow_map_size;
  return doc.dump(2) + "\n";
}

}  // namespace frameplan::scene
