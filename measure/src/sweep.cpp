#include "frameplan/measure/sweep.h"

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "frameplan/scene/catalog.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::measure {
namespace {

using Json = nlohmann::json;
using scene::SpecError;

[[noreturn]] void fail(const std::string& file, const std::string& path,
                       const std::string& expected) {
  throw SpecError(file, path, expected);
}

int whole(const Json& j, const std::string& file, const std::string& path, int lo, int hi) {
  if (!j.is_number_integer() || j.get<long long>() < lo || j.get<long long>() > hi) {
    fail(file, path,
         "expected a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
             "], got " + j.dump());
  }
  return j.get<int>();
}

struct Axes {
  std::vector<std::string> variant;
  std::vector<int> lights;
  std::vector<std::string> light_kind;
  std::vector<std::string> mesh;
  std::vector<std::array<int, 2>> resolution;
  std::vector<int> objects;
  std::vector<int> particles;
  std::vector<int> shadow_map_size = {0};  // 0: each algorithm's own
};

void read_axes(const Json& axes, const std::string& file, const std::string& prefix, Axes& out) {
  if (!axes.is_object()) fail(file, prefix, "expected an object of axes");
  for (const auto& [key, values] : axes.items()) {
    const std::string path = prefix + "." + key;
    if (!values.is_array() || values.empty()) fail(file, path, "expected a non-empty array");
    auto each = [&](const std::function<void(const Json&, const std::string&)>& f) {
      for (std::size_t i = 0; i < values.size(); ++i) {
        f(values[i], path + "[" + std::to_string(i) + "]");
      }
    };
    if (key == "variant") {
      out.variant.clear();
      each([&](const Json& v, const std::string& p) {
        if (!v.is_string()) fail(file, p, "expected a string subsystem.variant");
        const std::string id = v.get<std::string>();
        if (id != "frame.base") {
          const std::size_t dot = id.find('.');
          const auto subsystem =
              dot == std::string::npos ? std::nullopt : scene::parse_subsystem(id.substr(0, dot));
          if (!subsystem || !scene::is_variant(*subsystem, id.substr(dot + 1))) {
            fail(file, p,
                 "unknown variant \"" + id +
                     "\"; expected frame.base or subsystem.variant from the catalog "
                     "(e.g. shadows.shadow_map, physics.cpu.high)");
          }
        }
        out.variant.push_back(id);
      });
    } else if (key == "lights") {
      out.lights.clear();
      each([&](const Json& v, const std::string& p) {
        out.lights.push_back(whole(v, file, p, 0, scene::kMaxLights));
      });
    } else if (key == "light_kind") {
      out.light_kind.clear();
      each([&](const Json& v, const std::string& p) {
        if (!v.is_string() || (v != "dynamic" && v != "static")) {
          fail(file, p, "expected \"dynamic\" or \"static\"");
        }
        out.light_kind.push_back(v.get<std::string>());
      });
    } else if (key == "mesh") {
      out.mesh.clear();
      each([&](const Json& v, const std::string& p) {
        if (!v.is_string() || scene::find_builtin_mesh(v.get<std::string>()) == nullptr) {
          fail(file, p, "expected a built-in mesh: tiger, car, shapes or battleship");
        }
        out.mesh.push_back(v.get<std::string>());
      });
    } else if (key == "resolution") {
      out.resolution.clear();
      each([&](const Json& v, const std::string& p) {
        if (!v.is_array() || v.size() != 2) fail(file, p, "expected [width, height]");
        out.resolution.push_back({whole(v[0], file, p + "[0]", 1, scene::kMaxResolution),
                                  whole(v[1], file, p + "[1]", 1, scene::kMaxResolution)});
      });
    } else if (key == "objects") {
      out.objects.clear();
      each([&](const Json& v, const std::string& p) {
        out.objects.push_back(whole(v, file, p, 0, scene::kMaxObjects));
      });
    } else if (key == "particles") {
      out.particles.clear();
      each([&](const Json& v, const std::string& p) {
        out.particles.push_back(whole(v, file, p, 0, scene::kMaxParticles));
      });
    } else if (key == "shadow_map_size") {
      out.shadow_map_size.clear();
      each([&](const Json& v, const std::string& p) {
        out.shadow_map_size.push_back(whole(v, file, p, scene::kMinShadowMapSize, scene::kMaxShadowMapSize));
      });
    } else {
      fail(file, path,
           "unknown axis; expected variant, lights, light_kind, mesh, resolution, objects, "
           "particles or shadow_map_size");
    }
  }
}

bool excluded(const std::vector<Json>& rules, const std::map<std::string, Json>& values) {
  for (const Json& rule : rules) {
    bool all = true;
    for (const auto& [k, v] : rule.items()) {
      const auto it = values.find(k);
      if (it == values.end() || it->second != v) {
        all = false;
        break;
      }
    }
    if (all) return true;
  }
  return false;
}

}  // namespace

std::string RepetitionPolicy::validate() const {
  if (warmup_frames < 0) return "warmup_frames must be >= 0";
  if (min_frames < 1) return "min_frames must be >= 1";
  if (max_frames < min_frames) return "max_frames must be >= min_frames";
  if (!(target_relative_ci > 0 && target_relative_ci < 1)) {
    return "target_relative_ci must be in (0, 1)";
  }
  if (!(noisy_relative_ci >= target_relative_ci && noisy_relative_ci < 10)) {
    return "noisy_relative_ci must be >= target_relative_ci";
  }
  if (instances < 1 || instances > 16) return "instances must be in [1, 16]";
  return "";
}

Sweep load_sweep(const std::string& path, bool quick) {
  std::ifstream in(path);
  if (!in) fail(path, "", "cannot open the sweep file for reading");
  Json doc;
  try {
    doc = Json::parse(in);
  } catch (const Json::exception& e) {
    fail(path, "", std::string("not valid JSON: ") + e.what());
  }
  if (!doc.is_object()) fail(path, "", "expected an object");
  for (const auto& [key, value] : doc.items()) {
    static const std::set<std::string> kKeys = {"name",       "base",  "axes",    "exclude",
                                                "repetition", "quick", "accuracy"};
    if (kKeys.count(key) == 0) {
      fail(path, key,
           "unknown key; expected name, base, axes, exclude, repetition, quick or accuracy");
    }
  }
  Sweep sweep;
  sweep.file = path;
  if (!doc.contains("name") || !doc["name"].is_string() || doc["name"].get<std::string>().empty()) {
    fail(path, "name", "expected a non-empty string naming the sweep");
  }
  sweep.name = doc["name"].get<std::string>();
  if (doc.contains("accuracy")) {
    if (!doc["accuracy"].is_boolean()) fail(path, "accuracy", "expected true or false");
    sweep.accuracy = doc["accuracy"].get<bool>();
  }

  scene::SceneSpec base;
  base.effects.clear();
  if (doc.contains("base")) {
    try {
      base = scene::parse_scene(doc["base"].dump(), path);
    } catch (const SpecError& e) {
      fail(path, "base" + (e.json_path().empty() ? "" : "." + e.json_path()), e.expected());
    }
    if (base.shadow_map_size) {
      fail(path, "base.shadow_map_size", "the map size is swept as an axis (axes.shadow_map_size)");
    }
  }
  Axes axes;
  axes.variant = {"frame.base"};
  axes.lights = {base.lights()};
  axes.light_kind = {base.static_lights > 0 && base.dynamic_lights == 0 ? "static" : "dynamic"};
  axes.mesh = {base.mesh};
  axes.resolution = {{base.width, base.height}};
  axes.objects = {base.objects};
  axes.particles = {base.particles};
  if (doc.contains("axes")) read_axes(doc["axes"], path, "axes", axes);
  if (quick) {
    if (!doc.contains("quick")) fail(path, "quick", "--quick needs a \"quick\" section");
    const Json& q = doc["quick"];
    if (!q.is_object()) fail(path, "quick", "expected an object");
    for (const auto& [key, value] : q.items()) {
      if (key == "axes") {
        read_axes(value, path, "quick.axes", axes);
      } else if (key != "repetition") {
        fail(path, "quick." + key, "unknown key; expected axes or repetition");
      }
    }
  }

  auto read_repetition = [&](const Json& r, const std::string& p) {
    if (!r.is_object()) fail(path, p, "expected an object");
    for (const auto& [key, value] : r.items()) {
      const std::string vp = p + "." + key;
      if (key == "warmup_frames") {
        sweep.repetition.warmup_frames = whole(value, path, vp, 0, 100000);
      } else if (key == "min_frames") {
        sweep.repetition.min_frames = whole(value, path, vp, 1, 1000000);
      } else if (key == "max_frames") {
        sweep.repetition.max_frames = whole(value, path, vp, 1, 1000000);
      } else if (key == "instances") {
        sweep.repetition.instances = whole(value, path, vp, 1, 16);
      } else if (key == "target_relative_ci" || key == "noisy_relative_ci") {
        if (!value.is_number()) fail(path, vp, "expected a number");
        (key == "target_relative_ci" ? sweep.repetition.target_relative_ci
                                     : sweep.repetition.noisy_relative_ci) = value.get<double>();
      } else {
        fail(path, vp,
             "unknown key; expected warmup_frames, min_frames, max_frames, "
             "target_relative_ci, noisy_relative_ci or instances");
      }
    }
  };
  if (doc.contains("repetition")) read_repetition(doc["repetition"], "repetition");
  if (quick && doc["quick"].contains("repetition")) {
    read_repetition(doc["quick"]["repetition"], "quick.repetition");
  }
  if (const std::string problem = sweep.repetition.validate(); !problem.empty()) {
    fail(path, "repetition", problem);
  }

  std::vector<Json> exclude;
  if (doc.contains("exclude")) {
    if (!doc["exclude"].is_array()) fail(path, "exclude", "expected an array of objects");
    for (std::size_t i = 0; i < doc["exclude"].size(); ++i) {
      if (!doc["exclude"][i].is_object()) {
        fail(path, "exclude[" + std::to_string(i) + "]", "expected an object of axis values");
      }
      exclude.push_back(doc["exclude"][i]);
    }
  }

  int index = 0;
  for (const std::string& variant : axes.variant) {
    for (const auto& mesh : axes.mesh) {
      for (const auto& res : axes.resolution) {
        for (int objects : axes.objects) {
          for (int particles : axes.particles) {
            for (const std::string& kind : axes.light_kind) {
              for (int lights : axes.lights) {
                for (std::size_t m = 0; m < axes.shadow_map_size.size(); ++m) {
                  const int map_size = axes.shadow_map_size[m];
                  std::map<std::string, Json> values = {{"variant", variant},
                                                        {"mesh", mesh},
                                                        {"resolution", {res[0], res[1]}},
                                                        {"objects", objects},
                                                        {"particles", particles},
                                                        {"light_kind", kind},
                                                        {"lights", lights}};
                  if (map_size > 0) values["shadow_map_size"] = map_size;
                  if (excluded(exclude, values)) continue;
                  SweepConfig c;
                  c.index = index++;
                  c.variant = variant;
                  c.spec = base;
                  c.spec.mesh = mesh;
                  c.spec.width = res[0];
                  c.spec.height = res[1];
                  c.spec.objects = objects;
                  c.spec.particles = particles;
                  c.spec.static_lights = kind == "static" ? lights : 0;
                  c.spec.dynamic_lights = kind == "dynamic" ? lights : 0;
                  c.spec.light_positions.clear();
                  if (variant != "frame.base") {
                    const std::size_t dot = variant.find('.');
                    c.subsystem = variant.substr(0, dot);
                    c.spec.effects[*scene::parse_subsystem(c.subsystem)] =
                        scene::EffectChoice{false, variant.substr(dot + 1)};
                  }
                  if (map_size > 0) {
                    // Only an algorithm with a map takes a size, each within its own range:
                    // checked by the harness, which knows the algorithms (bench.h
                    // check_sweep), against the value's place in the file.
                    c.spec.shadow_map_size = map_size;
                    c.map_size_path = "axes.shadow_map_size[" + std::to_string(m) + "]";
                  }
                  std::ostringstream key;
                  key << "sweep=" << sweep.name << ";variant=" << variant << ";lights=" << lights
                      << ";light_kind=" << kind << ";mesh=" << mesh << ";resolution=" << res[0]
                      << "x" << res[1] << ";objects=" << objects << ";particles=" << particles;
                  // Keys of sweeps without the axis stay as they were (--resume finds them).
                  if (map_size > 0) key << ";shadow_map_size=" << map_size;
                  c.key = key.str();
                  sweep.configurations.push_back(std::move(c));
                }
              }
            }
          }
        }
      }
    }
  }
  if (sweep.configurations.empty()) fail(path, "axes", "the sweep expands to no configuration");
  return sweep;
}

Shard parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  auto number = [&](const std::string& s) {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 6) {
      throw std::invalid_argument("--shard \"" + text + "\": expected i/n with 0 <= i < n");
    }
    return std::stoi(s);
  };
  if (slash == std::string::npos) {
    throw std::invalid_argument("--shard \"" + text + "\": expected i/n with 0 <= i < n");
  }
  Shard s{number(text.substr(0, slash)), number(text.substr(slash + 1))};
  if (s.count < 1 || s.index >= s.count) {
    throw std::invalid_argument("--shard \"" + text + "\": expected i/n with 0 <= i < n");
  }
  return s;
}

std::vector<SweepConfig> shard_of(const std::vector<SweepConfig>& all, Shard shard) {
  std::vector<SweepConfig> out;
  for (const SweepConfig& c : all) {
    if (c.index % shard.count == shard.index) out.push_back(c);
  }
  return out;
}

}  // namespace frameplan::measure
