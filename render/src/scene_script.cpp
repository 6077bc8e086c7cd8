#include "frameplan/render/scene_script.h"

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <stdexcept>
#include <string>

#include "frameplan/scene/features.h"

namespace frameplan::render {

float object_radius_for_room(float room_size) {
  return static_cast<float>(scene::kObjectRadiusShare) * room_size;
}

void fit_mesh_to_room(Mesh& mesh, float room_size) {
  const Bounds b = bounds(mesh);
  const glm::vec3 centre = b.centre();
  const float half_diagonal = 0.5f * glm::length(b.max - b.min);
  const float scale = half_diagonal > 0.0f ? object_radius_for_room(room_size) / half_diagonal : 1.0f;
  for (glm::vec3& p : mesh.positions) p = (p - centre) * scale;
}

SceneScript::SceneScript(const scene::SceneSpec& spec) : layout_(spec) {
  objects_.reserve(layout_.objects().size());
  for (const scene::ObjectPlacement& p : layout_.objects()) {
    ObjectInstance o;
    o.world_from_object = glm::rotate(glm::translate(glm::mat4(1.0f), p.position), p.yaw,
                                      glm::vec3(0.0f, 1.0f, 0.0f));
    o.albedo = p.albedo;
    objects_.push_back(o);
  }
}

void SceneScript::set_object_transforms(std::span<const glm::mat4> world_from_object) {
  if (world_from_object.size() != objects_.size()) {
    throw std::invalid_argument("scene script: " + std::to_string(world_from_object.size()) +
                                " object transforms for " + std::to_string(objects_.size()) + " objects");
  }
  for (std::size_t i = 0; i < objects_.size(); ++i) objects_[i].world_from_object = world_from_object[i];
}

CameraState SceneScript::camera(std::int64_t frame) const {
  const scene::CameraPose pose = layout_.camera(frame);
  CameraState c;
  c.position = pose.position;
  c.target = pose.target;
  c.fov_deg = pose.fov_deg;
  c.near_plane = 0.05f;
  c.far_plane = 2.0f * layout_.room_size();
  glm::vec3 up(0.0f, 1.0f, 0.0f);
  if (!(glm::length(c.target - c.position) > 1e-6f)) c.target = c.position + glm::vec3(0, 0, 1);
  const glm::vec3 view_dir = glm::normalize(c.target - c.position);
  if (glm::length(glm::cross(view_dir, up)) < 1e-4f) up = glm::vec3(0, 0, 1);
  c.view = glm::lookAt(c.position, c.target, up);
  c.projection = glm::perspective(glm::radians(c.fov_deg), layout_.aspect(), c.near_plane, c.far_plane);
  return c;
}

void SceneScript::lights(std::int64_t frame, std::span<PointLight> out) const {
  const std::vector<scene::LightPath>& paths = layout_.light_paths();
  for (std::size_t i = 0; i < paths.size() && i < out.size(); ++i) {
    PointLight& l = out[i];
    l.color = paths[i].color;
    l.range = layout_.light_range();
    l.dynamic = paths[i].dynamic;
    l.position = layout_.light_position(i, frame);
  }
}

}  // namespace frameplan::render
