#include "frameplan/scene/features.h"

#include <fstream>
#include <sstream>

#include "frameplan/scene/scene_json.h"

namespace frameplan::scene {

std::int64_t count_obj_triangles(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SpecError(path, "", "cannot open the OBJ file for reading");
  std::int64_t triangles = 0;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.size() < 2 || line[0] != 'f' || (line[1] != ' ' && line[1] != '\t')) continue;
    std::istringstream words(line.substr(2));
    std::string vertex;
    int vertices = 0;
    while (words >> vertex) {
      if (vertex[0] == '#') break;
      ++vertices;
    }
    if (vertices < 3) {
      throw SpecError(path, "",
                      "line " + std::to_string(line_number) +
                          ": expected a face with at least 3 vertices, got " +
                          std::to_string(vertices));
    }
    triangles += vertices - 2;
  }
  return triangles;
}

std::map<std::string, double> Features::facts() const {
  return {
      {"lights", lights},
      {"static_lights", static_lights},
      {"dynamic_lights", dynamic_lights},
      {"light_nature", dynamic_lights > 0 ? 1.0 : 0.0},
      {"caster_distance", caster_distance},
      {"objects", objects},
      {"particle_count", particles},
      {"polygons", static_cast<double>(polygons)},
      {"pixels", static_cast<double>(pixels)},
  };
}

Features features(const SceneSpec& spec) {
  Features f;
  f.static_lights = spec.static_lights;
  f.dynamic_lights = spec.dynamic_lights;
  f.lights = spec.lights();
  if (const BuiltinMesh* m = find_builtin_mesh(spec.mesh)) {
    f.polygons_per_object = m->faces;
    f.mesh = *find_builtin_mesh_properties(spec.mesh);
  } else {
    f.polygons_per_object = count_obj_triangles(spec.mesh);
    f.mesh = obj_mesh_properties(spec.mesh);
  }
  f.objects = spec.objects;
  f.polygons = f.polygons_per_object * spec.objects;
  f.particles = spec.particles;
  f.pixels = static_cast<std::int64_t>(spec.width) * spec.height;
  f.caster_distance = spec.caster_distance;
  f.budget_fps = spec.budget_fps;
  f.budget_ms = 1000.0 / spec.budget_fps;
  for (Subsystem s : kAllSubsystems) {
    auto it = spec.effects.find(s);
    if (it != spec.effects.end()) f.active.push_back({s, it->second});
  }
  return f;
}

}  // namespace frameplan::scene
