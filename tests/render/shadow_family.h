// A generated family of hard shadow placements (tests/render/shadows_family_test.cpp):
// each case family sweeps the one thing that makes shadows hard for some algorithm, over
// a range rather than at one hand-picked point. Every scene is the default room (edge
// 100, floor at y = -50, casters fitted to a bounding radius of 4), static lights placed
// by `lights.positions`, the camera placed by `camera`, 320x180.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <glm/vec3.hpp>

#include "frameplan/render/mesh.h"
#include "frameplan/render/scene_script.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::render::testing {

struct FamilyCase {
  std::string name;
  scene::SceneSpec spec;
};

inline constexpr float kFloorY = -50.0f;
inline constexpr float kCasterRadius = 4.0f;  // 4% of the room edge

inline scene::Vec3 vec(glm::vec3 v) { return {v.x, v.y, v.z}; }

// The fitted mesh's lowest point below its centre (a yaw about y keeps it).
inline float half_height(const std::string& mesh_name) {
  Mesh mesh = load_mesh(mesh_name);
  fit_mesh_to_room(mesh, 100.0f);
  return -bounds(mesh).min.y;
}

inline scene::SceneSpec family_spec(const std::string& mesh, glm::vec3 caster,
                                    const std::vector<glm::vec3>& lights, glm::vec3 eye,
                                    glm::vec3 target, double fov_deg = 60, int objects = 1) {
  scene::SceneSpec spec;
  spec.width = 320;
  spec.height = 180;
  spec.seed = 5;
  spec.mesh = mesh;
  spec.objects = objects;
  spec.static_lights = static_cast<int>(lights.size());
  spec.dynamic_lights = 0;
  spec.mesh_position = vec(caster);
  spec.camera = scene::CameraSpec{vec(eye), vec(target), fov_deg};
  for (const glm::vec3& l : lights) spec.light_positions.push_back(vec(l));
  return spec;
}

inline std::string fmt(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

// Light distance from 1.2 to 37 caster radii: a caster on the floor lit from above at
// growing distance, then from the far corners of the room (the farthest the room allows:
// a caster's radius is a fixed share of the room's edge).
inline std::vector<FamilyCase> distance_family() {
  std::vector<FamilyCase> out;
  const glm::vec3 c(0.0f, kFloorY + half_height("car"), 0.0f);
  const glm::vec3 dir = glm::normalize(glm::vec3(0.35f, 1.0f, 0.2f));
  for (float radii : {1.2f, 1.6f, 2.5f, 4.0f, 8.0f, 16.0f, 23.0f}) {
    out.push_back({"radii_" + fmt("%.1f", radii),
                   family_spec("car", c, {c + dir * (radii * kCasterRadius)},
                               c + glm::vec3(-14.0f, 16.0f, -20.0f), c + glm::vec3(-3, -2, -2))});
  }
  const glm::vec3 corner(-38.0f, kFloorY + half_height("shapes"), -38.0f);
  const std::vector<glm::vec3> far = {{46, 46, 46}, {46, -30, 46}, {-38, 46, 46}, {46, 46, -38}};
  for (std::size_t i = 0; i < far.size(); ++i) {
    const float radii = glm::length(far[i] - corner) / kCasterRadius;
    const glm::vec3 away = glm::normalize(corner - far[i]);
    out.push_back({"far_corner_" + std::to_string(i) + "_radii_" + fmt("%.0f", radii),
                   family_spec("shapes", corner, {far[i]},
                               corner + glm::vec3(14.0f, 12.0f, 14.0f),
                               corner + glm::vec3(away.x, 0.0f, away.z) * 4.0f +
                                   glm::vec3(0, -3, 0))});
  }
  return out;
}

// Light elevation over the floor from 45 down to 2 degrees, 30 units from the point under
// the caster, then lights just over the floor: the shadow stretches across the floor to
// the wall, and the floor is lit at a grazing angle.
inline std::vector<FamilyCase> elevation_family() {
  std::vector<FamilyCase> out;
  for (const char* mesh : {"car", "battleship"}) {
    const glm::vec3 c(0.0f, kFloorY + half_height(mesh), 0.0f);
    const glm::vec3 toward(0.8f, 0.0f, 0.6f);        // to the light, in the floor's plane
    const glm::vec3 side(-0.6f, 0.0f, 0.8f);
    for (float degrees : {45.0f, 20.0f, 10.0f, 5.0f, 2.0f}) {
      const float e = glm::radians(degrees);
      const glm::vec3 light = glm::vec3(0.0f, kFloorY, 0.0f) +
                              30.0f * (toward * std::cos(e) + glm::vec3(0, std::sin(e), 0));
      out.push_back({std::string(mesh) + "_deg_" + fmt("%.0f", degrees),
                     family_spec(mesh, c, {light}, c + side * 18.0f + glm::vec3(0, 12, 0) + toward * 4.0f,
                                 c - toward * 10.0f + glm::vec3(0, -2, 0))});
    }
  }
  // The light a fraction of a unit to two units over the floor, 30 away: it grazes the
  // floor and the casters' sides, and much of each caster faces away from it.
  for (float height : {0.3f, 1.0f, 2.0f}) {
    const glm::vec3 c(0.0f, kFloorY + half_height("car"), 0.0f);
    out.push_back({"floor_graze_" + fmt("%.1f", height),
                   family_spec("car", c, {{30.0f, kFloorY + height, 5.0f}}, {4, -32, 18}, {0, -46, 0},
                               60, 2)});
  }
  return out;
}

// The eye inside a shadow volume: under a floating caster, lit from above at several
// heights and offsets, looking several ways.
inline std::vector<FamilyCase> eye_inside_family() {
  std::vector<FamilyCase> out;
  const glm::vec3 c(0.0f, -40.0f, 0.0f);
  const std::vector<glm::vec3> lights = {{0, -30, 0}, {1, -20, -1}, {-1, 0, 1}};
  const std::vector<glm::vec3> looks = {{12, -50, 9}, {-10, -49, -6}, {0, -50, 12}};
  for (std::size_t i = 0; i < lights.size(); ++i) {
    for (const char* mesh : {"car", "shapes"}) {
      out.push_back({std::string(mesh) + "_light_" + std::to_string(i),
                     family_spec(mesh, c, {lights[i]}, {0, -47, 0}, looks[i], 70)});
    }
  }
  return out;
}

// The near plane crossing a volume's side: the eye slides across a shadow's edge, just
// over the floor, looking down into it.
inline std::vector<FamilyCase> near_plane_family() {
  std::vector<FamilyCase> out;
  for (float x : {5.0f, 5.6f, 6.2f, 6.8f, 7.4f}) {
    out.push_back({"shapes_x_" + fmt("%.1f", x),
                   family_spec("shapes", {0, -40, 0}, {{0, -30, 0}}, {x, -46, 0}, {x, -50, -12}, 70)});
  }
  for (float z : {2.0f, 3.0f, 4.0f}) {
    out.push_back({"car_z_" + fmt("%.1f", z),
                   family_spec("car", {0, -40, 0}, {{0, -30, 0}}, {0, -46, z}, {-12, -50, z}, 70)});
  }
  return out;
}

// A caster resting on its receiver (its lowest point on the floor): the shadow meets the
// caster's contact, where the volume's side and the floor meet at the caster's edge.
inline std::vector<FamilyCase> touching_family() {
  std::vector<FamilyCase> out;
  const std::vector<glm::vec3> lights = {{10, -30, 6}, {-15, -42, -4}, {2, -20, -3}};
  for (const char* mesh : {"car", "shapes", "tiger"}) {
    const glm::vec3 c(0.0f, kFloorY + half_height(mesh), 0.0f);
    for (std::size_t i = 0; i < lights.size(); ++i) {
      out.push_back({std::string(mesh) + "_light_" + std::to_string(i),
                     family_spec(mesh, c, {lights[i]}, c + glm::vec3(12, 10, 16), c + glm::vec3(0, -2, 0))});
    }
  }
  return out;
}

// From 1 to 64 casters under two lights: shadows on shadows, casters small in the view.
inline std::vector<FamilyCase> casters_family() {
  std::vector<FamilyCase> out;
  for (int n : {1, 4, 12, 32, 64}) {
    out.push_back({"car_objects_" + std::to_string(n),
                   family_spec("car", {0, -40, 0}, {{8, -20, 6}, {-12, -25, -8}}, {0, -8, 46},
                               {0, -40, 0}, 70, n)});
  }
  return out;
}

// Lights in the room's eight corners (two a case), casters in the middle: the farthest a
// light can be, at every angle to the floor and walls.
inline std::vector<FamilyCase> room_corners_family() {
  std::vector<FamilyCase> out;
  const float k = 47.0f;
  const std::vector<std::pair<glm::vec3, glm::vec3>> pairs = {
      {{k, k, k}, {-k, k, -k}}, {{k, k, -k}, {-k, k, k}},
      {{k, -k, k}, {-k, -k, -k}}, {{k, -k, -k}, {-k, -k, k}}};
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    out.push_back({"pair_" + std::to_string(i),
                   family_spec("car", {0, -40, 0}, {pairs[i].first, pairs[i].second},
                               {0, -20, 40}, {0, -45, 0}, 75, 4)});
  }
  return out;
}

// A light inside the caster's bounding box, close to its surface: each upper corner of
// the box pulled in 15% toward the centre (the car does not fill its corners).
inline std::vector<FamilyCase> inside_box_family() {
  std::vector<FamilyCase> out;
  Mesh mesh = load_mesh("car");
  fit_mesh_to_room(mesh, 100.0f);
  const Bounds b = bounds(mesh);
  for (int corner = 0; corner < 4; ++corner) {
    const glm::vec3 local((corner & 1) ? b.max.x : b.min.x, b.max.y, (corner & 2) ? b.max.z : b.min.z);
    const glm::vec3 pulled = local - 0.15f * (local - b.centre());
    scene::SceneSpec spec = family_spec("car", {0, -40, 0}, {}, {4, -32, 18}, {0, -46, 0});
    const SceneScript script(spec);  // object 0's seeded yaw: place the light through it
    const glm::vec3 light =
        glm::vec3(script.objects()[0].world_from_object * glm::vec4(pulled, 1.0f));
    spec.static_lights = 1;
    spec.light_positions = {vec(light)};
    out.push_back({"corner_" + std::to_string(corner), spec});
  }
  return out;
}

}  // namespace frameplan::render::testing
