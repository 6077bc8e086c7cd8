// The reflection groupings as GL passes (private to render/src/;
// reflection/reflection_settings.h says what each level does). Made in the constructor:
// the RGBA8 cube map; for low and high its FBO, depth buffer, six face Frame blocks and the
// face program; for medium the CPU renderer and its staging buffer; the sphere and its
// program. Low renders its cube once, in the constructor.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "../gl_functions.h"
#include "frameplan/render/reflection/cpu_cube_renderer.h"
#include "frameplan/render/reflection/reflection_settings.h"
#include "frameplan/render/shadow_technique.h"

namespace frameplan::render {

inline constexpr int kEnvTextureUnit = 6;

struct ReflectionScene {
  ShadowGeometry geometry;   // the renderer's scene (draw_scene)
  float room_size = 100.0f;
  float ambient = 0.12f;
  GLuint lights_ssbo = 0;    // binding 2, the lights of the frame
};

class ReflectionStage {
 public:
  // `level`: 0 low, 1 medium, 2 high. `lights`: the lights of frame 0 (the static cube).
  ReflectionStage(const gl::Functions& gl, int level, const ReflectionSettings& settings,
                  const ReflectionScene& scene, glm::vec3 centre, float radius,
                  std::span<const PointLight> lights);
  ~ReflectionStage();
  ReflectionStage(const ReflectionStage&) = delete;
  ReflectionStage& operator=(const ReflectionStage&) = delete;

  // Brings the cube map up to this frame (medium: CPU render + upload; high: six GPU
  // faces; low: nothing). The lights storage buffer must hold `lights` already.
  void update(std::span<const PointLight> lights);
  // Draws the sphere into the bound framebuffer (depth LESS, written).
  void draw_sphere(GLuint frame_ubo);

  int faces_rendered_gpu() const { return faces_gpu_; }
  int faces_uploaded() const { return faces_uploaded_; }
  std::int64_t bytes() const;
  int programs() const { return env_program_ != 0 ? 2 : 1; }
  glm::vec3 centre() const { return centre_; }
  float radius() const { return radius_; }

 private:
  void build(std::span<const PointLight> lights);
  void release();
  void render_gpu_faces(int light_count);

  const gl::Functions& gl_;
  int level_;
  ReflectionSettings settings_;
  ReflectionScene scene_;
  glm::vec3 centre_;
  float radius_;
  int size_;
  GLuint cube_ = 0, fbo_ = 0, depth_rb_ = 0, env_program_ = 0, sphere_program_ = 0;
  GLuint face_ubo_[6] = {0, 0, 0, 0, 0, 0};
  GLuint sphere_vao_ = 0, sphere_vbo_ = 0, sphere_ibo_ = 0;
  GLsizei sphere_index_count_ = 0;
  GLint u_env_ambient_ = -1, u_env_light_count_ = -1, u_sphere_ = -1, u_eta_ = -1;
  std::unique_ptr<CpuCubeRenderer> cpu_;
  std::vector<std::uint8_t> staging_;
  int faces_gpu_ = 0, faces_uploaded_ = 0;
};

}  // namespace frameplan::render
