// Features: the numbers a spec implies, as every later stage needs them.
//
// The cost models take features as their inputs and the selector takes them as facts
// (the scene half of the fact database, thesis F1; the other half is load from
// measurements or the models). `facts()` gives them under the names the knowledge
// bases in data/knowledge/ use.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "frameplan/scene/mesh_properties.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::scene {

struct ActiveSubsystem {
  Subsystem subsystem;
  EffectChoice choice;
  bool operator==(const ActiveSubsystem&) const = default;
};

struct Features {
  int static_lights = 0;
  int dynamic_lights = 0;
  int lights = 0;
  std::int64_t polygons_per_object = 0;  // triangles of the chosen mesh
  MeshProperties mesh;                   // of one object (mesh_properties.h)
  int objects = 0;
  std::int64_t polygons = 0;  // polygons_per_object x objects
  int particles = 0;
  std::int64_t pixels = 0;
  double caster_distance = 0;
  double budget_fps = 0;
  double budget_ms = 0;
  std::vector<ActiveSubsystem> active;  // in catalog order; subsystems not called for are absent

  // Scene facts by name: lights, static_lights, dynamic_lights, light_nature (1 when any
  // light is dynamic), caster_distance, objects, particle_count (not `particles`: a knowledge
  // base's output for the particle subsystem already has that name), polygons, pixels.
  std::map<std::string, double> facts() const;
};

// Throws SpecError when the mesh is an OBJ file that cannot be read.
// `mesh` comes from the built-in table or is computed from the OBJ file.
Features features(const SceneSpec& spec);

// Triangles in an OBJ file: each `f` line with n vertices counts n - 2. Throws SpecError
// naming the file and line for a face with fewer than three vertices.
std::int64_t count_obj_triangles(const std::string& path);

}  // namespace frameplan::scene
