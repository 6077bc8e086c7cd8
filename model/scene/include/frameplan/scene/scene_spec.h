// SceneSpec: what a scene calls for.
//
// A spec names the resolution, the mesh and how many objects, the lights (static and
// dynamic), where the shadow casters are relative to the viewer, the particles, the
// frame budget, and for each subsystem either a variant, `auto` (the selector picks) or
// nothing. A subsystem the spec does not name is not built, rendered, simulated,
// modelled or put to the selector (docs/design.md: simulate only the effects a scene calls
// for). Specs are read from and written to JSON with the keys docs/design.md fixes; see
// scene_json.h.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "frameplan/scene/catalog.h"

namespace frameplan::scene {

using Vec3 = std::array<double, 3>;

// The built-in procedural meshes and their face counts (the thesis's DirectX SDK
// samples; 599 faces cannot close a triangle mesh, so `tiger` is open).
struct BuiltinMesh {
  const char* name;
  int faces;
  bool closed;
};
inline constexpr std::array<BuiltinMesh, 4> kBuiltinMeshes = {{
    {"tiger", 599, false},
    {"car", 1628, true},
    {"shapes", 4136, true},
    {"battleship", 9664, true},
}};
const BuiltinMesh* find_builtin_mesh(const std::string& name);

// What a spec says for one subsystem: a fixed variant id, or `auto`.
struct EffectChoice {
  bool automatic = false;
  std::string variant;  // catalog id without the subsystem prefix; empty when automatic
  bool operator==(const EffectChoice&) const = default;
};

struct CameraSpec {
  Vec3 position = {0, 0, 0};
  Vec3 target = {0, 0, 1};
  double fov_deg = 60;
  bool operator==(const CameraSpec&) const = default;
};

struct SceneSpec {
  int width = 1920;
  int height = 1080;
  std::uint64_t seed = 1;
  // A built-in mesh name or a path to an OBJ file (relative paths are resolved against
  // the spec file's folder when it is read).
  std::string mesh = "battleship";
  int objects = 1;
  int static_lights = 0;
  int dynamic_lights = 1;
  double caster_distance = 20;  // world units from the viewer
  int particles = 0;
  double budget_fps = 60;
  std::map<Subsystem, EffectChoice> effects;

  double room_size = 100;  // edge of the cubic room, centred on the origin
  std::optional<CameraSpec> camera;
  std::optional<Vec3> mesh_position;
  std::vector<Vec3> light_positions;  // the first lights' positions at frame 0
  // The edge in texels of the shadow algorithm's map or table (shadow_map and
  // chan_durand's shadow map, mccool's depth map, thakur's angular table), for sweeping
  // what accuracy costs in time; unset, each algorithm's own default. Each algorithm has
  // its own range, checked where it is built (render/shadows/factory.h); an algorithm
  // with no map refuses it.
  std::optional<int> shadow_map_size;

  int lights() const { return static_lights + dynamic_lights; }
  bool calls_for(Subsystem s) const { return effects.count(s) != 0; }
  // The largest caster distance a spec may ask for: the thesis's 90 world units in the
  // default room of 100, and the same 0.9 share of the edge in a larger room.
  double max_caster_distance() const;

  bool operator==(const SceneSpec&) const = default;
};

// Limits a spec is checked against (besides signs and finiteness).
inline constexpr int kMaxResolution = 16384;
inline constexpr int kMaxLights = 1024;
inline constexpr int kMaxObjects = 1000000;
inline constexpr int kMaxParticles = 100000000;
// shadow_map_size: the widest range any algorithm takes (each checks its own).
inline constexpr int kMinShadowMapSize = 16;
inline constexpr int kMaxShadowMapSize = 4096;

}  // namespace frameplan::scene
