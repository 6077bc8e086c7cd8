// SceneScript: where everything in the thesis scene is at each frame, as the renderer
// draws it.
//
// The scene: a cubic room (edge spec.room_size, centred on the origin), spec.objects
// copies of one mesh, spec.lights() point lights and a camera. Where they are is
// scene::SceneLayout (scene/layout.h, shared with the cost models): a pure function of
// the spec (seed included) and the frame index, so a frame can be rendered on its own and
// two runs agree exactly. This adds what the renderer needs on top: the objects'
// transforms, the camera's matrices and the lights' ranges.
//
// Meshes are fitted (fit_mesh_to_room) to a bounding radius of 4% of the room edge (4
// world units in the default room) and centred, so caster distances mean the same for
// every mesh.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "frameplan/render/mesh.h"
#include "frameplan/scene/layout.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::render {

// The scripted camera's swing period (scene/layout.h).
inline constexpr int kCameraSwingPeriodFrames = scene::kCameraSwingPeriodFrames;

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
  // Moves the objects (a simulation placed them): one transform per object, in order.
  // Throws std::invalid_argument for another count.
  void set_object_transforms(std::span<const glm::mat4> world_from_object);
  float room_size() const { return layout_.room_size(); }
  float object_radius() const { return layout_.object_radius(); }
  int light_count() const { return static_cast<int>(layout_.light_paths().size()); }
  bool camera_scripted() const { return layout_.camera_scripted(); }
  const scene::SceneLayout& layout() const { return layout_; }

  CameraState camera(std::int64_t frame) const;
  // Fills `out` (size light_count()) with the lights at `frame`; allocates nothing.
  void lights(std::int64_t frame, std::span<PointLight> out) const;

 private:
  scene::SceneLayout layout_;
  std::vector<ObjectInstance> objects_;
};

}  // namespace frameplan::render
