// SceneScript: where everything in the thesis scene is at each frame.
//
// The scene: a cubic room (edge spec.room_size, centred on the origin), spec.objects
// copies of one mesh, spec.lights() point lights and a camera. Everything is a pure
// function of the spec (seed included) and the frame index, so a frame can be rendered
// on its own and two runs agree exactly.
//
// - Meshes are fitted (fit_mesh_to_room) to a bounding radius of 4% of the room edge (4
//   world units in the default room) and centred, so caster distances mean the same for
//   every mesh.
// - Object 0 sits at spec.mesh_position, or by default on the room's diagonal so that
//   the camera fits `caster_distance` away inside the room; the other copies are laid
//   on a grid in the plane facing the camera around it (so they are all at about the
//   caster distance), each turned by a seeded angle.
// - The scripted camera stays caster_distance (at least 1.2 mesh radii) from object 0
//   and swings +-15 degrees around it with a period of 240 frames; spec.camera fixes it.
// - Light i starts at spec.light_positions[i] when given, else at a seeded point in the
//   upper room; static lights stay, dynamic lights (the last spec.dynamic_lights ones)
//   circle their start on seeded paths, moving every frame.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "frameplan/render/mesh.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::render {

// The scripted camera's swing period. Every animated quantity repeats within it or (the
// dynamic lights, 90-210 frames) has gone round at least once, so frames spread over one
// period sample the scene's whole animation.
inline constexpr int kCameraSwingPeriodFrames = 240;

struct CameraState {
  glm::vec3 position{0.0f};
  glm::vec3 target{0.0f, 0.0f, 1.0f};
  float fov_deg = 60.0f;
  float near_plane = 0.1f;
  float far_plane = 200.0f;
  glm::mat4 view{1.0f};
  glm::mat4 projection{1.0f};
};

struct PointLight {
  glm::vec3 position{0.0f};
  glm::vec3 color{1.0f};
  float range = 35.0f;  // distance at which the light's attenuation halves
  bool dynamic = false;
};

struct ObjectInstance {
  glm::mat4 world_from_object{1.0f};
  glm::vec3 albedo{0.7f};
};

// The bounding radius every mesh is fitted to: 4% of the room edge.
float object_radius_for_room(float room_size);
// Centres the mesh on its bounds and scales it to object_radius_for_room (half the
// bounds' diagonal); normals are kept (uniform scale).
void fit_mesh_to_room(Mesh& mesh, float room_size);

class SceneScript {
 public:
  explicit SceneScript(const scene::SceneSpec& spec);

  const std::vector<ObjectInstance>& objects() const { return objects_; }
  float room_size() const { return room_size_; }
  float object_radius() const { return object_radius_; }
  int light_count() const { return static_cast<int>(bases_.size()); }
  bool camera_scripted() const { return camera_scripted_; }

  CameraState camera(std::int64_t frame) const;
  // Fills `out` (size light_count()) with the lights at `frame`; allocates nothing.
  void lights(std::int64_t frame, std::span<PointLight> out) const;

 private:
  struct LightPath {
    glm::vec3 base;
    glm::vec3 color;
    bool dynamic;
    float radius;
    float period_frames;
    float phase;
  };
  float aspect_;
  float room_size_;
  float object_radius_;
  float light_range_;
  bool camera_scripted_;
  scene::CameraSpec fixed_camera_;
  glm::vec3 mesh_position_;
  glm::vec3 camera_offset_;  // from object 0 to the camera at frame 0
  std::vector<ObjectInstance> objects_;
  std::vector<LightPath> bases_;
};

}  // namespace frameplan::render
