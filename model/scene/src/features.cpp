#include "frameplan/scene/features.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "frameplan/scene/layout.h"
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

double camera_elevation_sine() {
  const auto& d = kCameraDiagonal;
  return d[1] / std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

namespace {

int grid_side(int objects) {
  return static_cast<int>(std::ceil(std::sqrt(static_cast<double>(std::max(objects, 0)))));
}

}  // namespace

double object_grid_spacing(int objects, double room_size) {
  const double r = kObjectRadiusShare * room_size;
  return std::min(2.6 * r, 0.8 * room_size / std::max(grid_side(objects), 1));
}

std::vector<std::pair<double, double>> object_grid_offsets(int objects) {
  const int side = grid_side(objects);
  std::vector<std::pair<double, double>> cells;
  cells.reserve(static_cast<std::size_t>(side) * side);
  const double middle = 0.5 * (side - 1);
  for (int j = 0; j < side; ++j) {
    for (int i = 0; i < side; ++i) cells.emplace_back(i - middle, j - middle);
  }
  std::stable_sort(cells.begin(), cells.end(), [](const auto& a, const auto& b) {
    return a.first * a.first + a.second * a.second < b.first * b.first + b.second * b.second;
  });
  if (objects <= 0) return {};
  const auto first = cells[0];
  cells.resize(static_cast<std::size_t>(objects));
  for (auto& c : cells) c = {c.first - first.first, c.second - first.second};
  return cells;
}

double visible_objects(const SceneSpec& spec) { return view_coverage_of(spec).in_view; }

double object_pixels(const SceneSpec& spec) {
  return view_coverage_of(spec).sphere_screens * static_cast<double>(spec.width) * spec.height;
}

Features features(const SceneSpec& spec) {
  Features f;
  f.static_lights = spec.static_lights;
  f.dynamic_lights = spec.dynamic_lights;
  f.lights = spec.lights();
  const BuiltinMesh* builtin = find_builtin_mesh(spec.mesh);
  f.polygons_per_object = builtin != nullptr ? builtin->faces : count_obj_triangles(spec.mesh);
  f.mesh = mesh_properties_of(spec.mesh);
  f.objects = spec.objects;
  f.polygons = f.polygons_per_object * spec.objects;
  f.particles = spec.particles;
  f.pixels = static_cast<std::int64_t>(spec.width) * spec.height;
  const ViewCoverage view = view_coverage_of(spec);
  f.visible_objects = view.in_view;
  f.object_pixels = view.sphere_screens * static_cast<double>(f.pixels);
  if (spec.effects.count(Subsystem::kShadows) != 0) {
    for (const VolumeCoverage& c : volume_coverage_per_light(spec)) {
      f.volume_pixels += c.fill * static_cast<double>(f.pixels);
      f.volume_span_px += c.span_px;
      f.cube_faces += c.cube_faces;
      f.cube_texels += c.cube_texels;
    }
  }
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
