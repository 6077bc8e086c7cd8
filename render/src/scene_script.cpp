#include "frameplan/render/scene_script.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "frameplan/scene/features.h"

namespace frameplan::render {
namespace {

constexpr float kPi = 3.14159265358979323846f;

// splitmix64: the same numbers on every platform and library (unlike <random>'s
// distributions).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  float uniform(float lo, float hi) {
    const double unit = static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0);
    return lo + static_cast<float>(unit) * (hi - lo);
  }

 private:
  std::uint64_t state_;
};

glm::vec3 to_vec3(const scene::Vec3& v) {
  return glm::vec3(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
}

glm::vec3 clamp_into_room(glm::vec3 p, float half, float inset) {
  const float limit = std::max(half - inset, 0.0f);
  return glm::clamp(p, glm::vec3(-limit), glm::vec3(limit));
}

// The seeded palette: muted, distinct albedos.
glm::vec3 albedo_for(Rng& rng) {
  const float hue = rng.uniform(0.0f, 1.0f);
  const glm::vec3 k(0.0f, 2.0f / 3.0f, 1.0f / 3.0f);
  glm::vec3 c;
  for (int i = 0; i < 3; ++i) {
    const float t = std::fabs(std::fmod(hue + k[i], 1.0f) * 6.0f - 3.0f) - 1.0f;
    c[i] = std::clamp(t, 0.0f, 1.0f);
  }
  return glm::mix(glm::vec3(0.75f), c, 0.55f);
}

}  // namespace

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

SceneScript::SceneScript(const scene::SceneSpec& spec)
    : aspect_(static_cast<float>(spec.width) / static_cast<float>(spec.height)),
      room_size_(static_cast<float>(spec.room_size)),
      object_radius_(object_radius_for_room(static_cast<float>(spec.room_size))),
      light_range_(0.35f * static_cast<float>(spec.room_size)),
      camera_scripted_(!spec.camera.has_value()),
      fixed_camera_(spec.camera.value_or(scene::CameraSpec{})) {
  const float half = 0.5f * room_size_;
  Rng rng(spec.seed * 0x2545f4914f6cdd1dull + 0x1234567ull);

  // Object 0 and the camera.
  const glm::vec3 diagonal = glm::normalize(glm::vec3(1.0f, 0.35f, 0.8f));
  const float distance =
      std::max(static_cast<float>(spec.caster_distance), 1.2f * object_radius_);
  if (spec.mesh_position) {
    mesh_position_ = clamp_into_room(to_vec3(*spec.mesh_position), half, object_radius_);
  } else {
    mesh_position_ = clamp_into_room(-diagonal * (0.5f * distance), half, object_radius_);
  }
  const glm::vec3 camera0 = clamp_into_room(mesh_position_ + diagonal * distance, half, 0.5f);
  camera_offset_ = camera0 - mesh_position_;

  // Copies on a grid in the plane facing the camera, nearest the centre first.
  // (scene/features.h: the layout the cost models count the objects in view from.)
  const int n = spec.objects;
  const float spacing = static_cast<float>(scene::object_grid_spacing(n, spec.room_size));
  const glm::vec3 forward = glm::normalize(-camera_offset_);
  const glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0.0f, 1.0f, 0.0f)));
  const glm::vec3 up = glm::cross(right, forward);
  const std::vector<std::pair<double, double>> cells = scene::object_grid_offsets(n);
  objects_.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const auto [cx, cy] = cells[static_cast<std::size_t>(k)];
    const glm::vec2 cell = glm::vec2(static_cast<float>(cx), static_cast<float>(cy)) * spacing;
    const glm::vec3 p = clamp_into_room(mesh_position_ + right * cell.x + up * cell.y, half,
                                        object_radius_);
    const float yaw = rng.uniform(0.0f, 2.0f * kPi);
    ObjectInstance o;
    o.world_from_object = glm::rotate(glm::translate(glm::mat4(1.0f), p), yaw,
                                      glm::vec3(0.0f, 1.0f, 0.0f));
    o.albedo = albedo_for(rng);
    objects_.push_back(o);
  }

  // Lights: static first, then dynamic.
  const int lights = spec.lights();
  const float intensity = 1.3f / std::sqrt(static_cast<float>(std::max(lights, 1)));
  bases_.reserve(static_cast<std::size_t>(lights));
  for (int i = 0; i < lights; ++i) {
    LightPath path;
    const glm::vec3 seeded(rng.uniform(-0.4f, 0.4f) * room_size_,
                           rng.uniform(0.05f, 0.42f) * room_size_,
                           rng.uniform(-0.4f, 0.4f) * room_size_);
    path.base = i < static_cast<int>(spec.light_positions.size())
                    ? to_vec3(spec.light_positions[static_cast<std::size_t>(i)])
                    : seeded;
    path.color = intensity * glm::vec3(rng.uniform(0.8f, 1.0f), rng.uniform(0.8f, 1.0f),
                                       rng.uniform(0.8f, 1.0f));
    path.dynamic = i >= spec.static_lights;
    path.radius = 0.12f * room_size_;
    path.period_frames = rng.uniform(90.0f, 210.0f);
    path.phase = rng.uniform(0.0f, 2.0f * kPi);
    bases_.push_back(path);
  }
}

CameraState SceneScript::camera(std::int64_t frame) const {
  CameraState c;
  if (camera_scripted_) {
    const float swing = glm::radians(15.0f) *
                        std::sin(2.0f * kPi * static_cast<float>(frame % kCameraSwingPeriodFrames) /
                                 static_cast<float>(kCameraSwingPeriodFrames));
    const glm::vec3 offset =
        glm::vec3(glm::rotate(glm::mat4(1.0f), swing, glm::vec3(0.0f, 1.0f, 0.0f)) *
                  glm::vec4(camera_offset_, 0.0f));
    c.position = clamp_into_room(mesh_position_ + offset, 0.5f * room_size_, 0.5f);
    c.target = mesh_position_;
    c.fov_deg = 60.0f;
  } else {
    c.position = to_vec3(fixed_camera_.position);
    c.target = to_vec3(fixed_camera_.target);
    c.fov_deg = static_cast<float>(fixed_camera_.fov_deg);
  }
  c.near_plane = 0.05f;
  c.far_plane = 2.0f * room_size_;
  glm::vec3 up(0.0f, 1.0f, 0.0f);
  if (!(glm::length(c.target - c.position) > 1e-6f)) c.target = c.position + glm::vec3(0, 0, 1);
  const glm::vec3 view_dir = glm::normalize(c.target - c.position);
  if (glm::length(glm::cross(view_dir, up)) < 1e-4f) up = glm::vec3(0, 0, 1);
  c.view = glm::lookAt(c.position, c.target, up);
  c.projection = glm::perspective(glm::radians(c.fov_deg), aspect_, c.near_plane, c.far_plane);
  return c;
}

void SceneScript::lights(std::int64_t frame, std::span<PointLight> out) const {
  const float half = 0.5f * room_size_;
  for (std::size_t i = 0; i < bases_.size() && i < out.size(); ++i) {
    const LightPath& path = bases_[i];
    PointLight& l = out[i];
    l.color = path.color;
    l.range = light_range_;
    l.dynamic = path.dynamic;
    if (!path.dynamic) {
      l.position = path.base;
      continue;
    }
    const float a = path.phase + 2.0f * kPi *
                                     static_cast<float>(std::fmod(static_cast<double>(frame),
                                                                  path.period_frames)) /
                                     path.period_frames;
    l.position = clamp_into_room(
        path.base + path.radius * glm::vec3(std::cos(a), 0.3f * std::sin(2.0f * a), std::sin(a)),
        half, 1.0f);
  }
}

}  // namespace frameplan::render
