#include "reflection_stage.h"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "../shading/shading_shaders.h"
#include "../shadows/gl_util.h"
#include "reflection_shaders.h"

namespace frameplan::render {
namespace {

constexpr int kSphereSlices = 32;
constexpr int kSphereStacks = 16;

}  // namespace

void ReflectionSettings::validate() const {
  auto check = [](bool ok, const char* field, const char* range) {
    if (!ok) throw std::invalid_argument(std::string("reflection settings: ") + field + " must be in " + range);
  };
  check(cube_face_size >= 8 && cube_face_size <= 2048, "cube_face_size", "[8, 2048]");
  check(cpu_threads >= 1 && cpu_threads <= 64, "cpu_threads", "[1, 64]");
  check(radius >= 0 && std::isfinite(radius), "radius", "[0, inf) (0: the objects' radius)");
  check(refraction_index >= 1 && refraction_index <= 3, "refraction_index", "[1, 3]");
  check(dispersion >= 0 && dispersion <= 0.5f, "dispersion", "[0, 0.5]");
  if (centre) {
    check(std::isfinite(centre->x) && std::isfinite(centre->y) && std::isfinite(centre->z), "centre",
          "finite coordinates");
  }
}

ReflectionStage::ReflectionStage(const gl::Functions& gl, int level,
                                 const ReflectionSettings& settings, const ReflectionScene& scene,
                                 glm::vec3 centre, float radius, std::span<const PointLight> lights)
    : gl_(gl),
      level_(level),
      settings_(settings),
      scene_(scene),
      centre_(centre),
      radius_(radius),
      size_(settings.cube_face_size) {
  try {
    build(lights);
  } catch (...) {
    release();
    throw;
  }
}

void ReflectionStage::build(std::span<const PointLight> lights) {
  const gl::Functions& gl = gl_;
  const int level = level_;
  const ReflectionSettings& settings = settings_;
  // Sphere: unit positions (normal = position), CCW seen from outside.
  std::vector<float> positions;
  std::vector<std::uint32_t> indices;
  for (int j = 0; j <= kSphereStacks; ++j) {
    const float theta = static_cast<float>(M_PI) * static_cast<float>(j) / kSphereStacks;
    for (int i = 0; i <= kSphereSlices; ++i) {
      const float phi = 2.0f * static_cast<float>(M_PI) * static_cast<float>(i) / kSphereSlices;
      positions.push_back(std::sin(theta) * std::cos(phi));
      positions.push_back(std::cos(theta));
      positions.push_back(std::sin(theta) * std::sin(phi));
    }
  }
  for (int j = 0; j < kSphereStacks; ++j) {
    for (int i = 0; i < kSphereSlices; ++i) {
      const auto a = static_cast<std::uint32_t>(j * (kSphereSlices + 1) + i);
      const auto b = a + kSphereSlices + 1;
      indices.insert(indices.end(), {a, a + 1, b, a + 1, b + 1, b});
    }
  }
  sphere_index_count_ = static_cast<GLsizei>(indices.size());
  gl.GenVertexArrays(1, &sphere_vao_);
  gl.BindVertexArray(sphere_vao_);
  gl.GenBuffers(1, &sphere_vbo_);
  gl.BindBuffer(GL_ARRAY_BUFFER, sphere_vbo_);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(positions.size() * sizeof(float)),
                positions.data(), GL_STATIC_DRAW);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
  gl.GenBuffers(1, &sphere_ibo_);
  gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, sphere_ibo_);
  gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(std::uint32_t)),
                indices.data(), GL_STATIC_DRAW);
  gl.BindVertexArray(0);

  const std::string header =
      std::string("#version 450 core\n#define REFRACTION ") + (level == 2 ? "1\n" : "0\n");
  sphere_program_ = shadows::build_program(gl, shaders::kSphereVertex,
                                           (header + shaders::kSphereFragment).c_str(), "reflector");
  u_sphere_ = gl.GetUniformLocation(sphere_program_, "u_sphere");
  u_eta_ = gl.GetUniformLocation(sphere_program_, "u_eta");

  gl.GenTextures(1, &cube_);
  gl.BindTexture(GL_TEXTURE_CUBE_MAP, cube_);
  gl.TexStorage2D(GL_TEXTURE_CUBE_MAP, 1, GL_RGBA8, size_, size_);
  gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
  gl.BindTexture(GL_TEXTURE_CUBE_MAP, 0);

  if (level == 1) {
    CpuCubeSettings cpu_settings;
    cpu_settings.face_size = size_;
    cpu_settings.threads = settings.cpu_threads;
    cpu_ = std::make_unique<CpuCubeRenderer>(cpu_settings);
    staging_.assign(cpu_->output_bytes(), 0);
    return;
  }
  // GPU faces (low once, high every frame): the scene through the grouped vertex shader,
  // each face's Frame block (90-degree view from the centre, GL face orientation).
  env_program_ = shadows::build_program(gl, (std::string("#version 450 core\n") + shaders::kGroupedVertex).c_str(),
                                        (std::string("#version 450 core\n") + shaders::kEnvFragment).c_str(),
                                        "environment face");
  u_env_ambient_ = gl.GetUniformLocation(env_program_, "u_ambient");
  u_env_light_count_ = gl.GetUniformLocation(env_program_, "u_light_count");
  static const glm::vec3 kDir[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  static const glm::vec3 kUp[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
  const float far_plane = 4.0f * scene_.room_size;
  const glm::mat4 projection = glm::perspective(glm::radians(90.0f), 1.0f, 0.05f, far_plane);
  for (int f = 0; f < 6; ++f) {
    const glm::mat4 view_proj = projection * glm::lookAt(centre_, centre_ + kDir[f], kUp[f]);
    float block[20];
    std::memcpy(block, glm::value_ptr(view_proj), sizeof(float) * 16);
    block[16] = centre_.x;
    block[17] = centre_.y;
    block[18] = centre_.z;
    block[19] = 1.0f;
    gl.GenBuffers(1, &face_ubo_[f]);
    gl.BindBuffer(GL_UNIFORM_BUFFER, face_ubo_[f]);
    gl.BufferData(GL_UNIFORM_BUFFER, sizeof block, block, GL_STATIC_DRAW);
  }
  gl.BindBuffer(GL_UNIFORM_BUFFER, 0);
  gl.GenRenderbuffers(1, &depth_rb_);
  gl.BindRenderbuffer(GL_RENDERBUFFER, depth_rb_);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, size_, size_);
  gl.GenFramebuffers(1, &fbo_);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb_);
  gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_CUBE_MAP_POSITIVE_X, cube_, 0);
  const GLenum draw_buffer = GL_COLOR_ATTACHMENT0;
  gl.DrawBuffers(1, &draw_buffer);
  if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw std::runtime_error("renderer: the " + std::to_string(size_) +
                             "^2 RGBA8 reflection cube map framebuffer is incomplete");
  }
  if (level == 0) {
    render_gpu_faces(static_cast<int>(lights.size()));  // the static cube map, once
  }
}

ReflectionStage::~ReflectionStage() { release(); }

void ReflectionStage::release() {
  for (GLuint& b : face_ubo_) {
    if (b) gl_.DeleteBuffers(1, &b);
  }
  for (GLuint b : {sphere_vbo_, sphere_ibo_}) {
    if (b) gl_.DeleteBuffers(1, &b);
  }
  for (GLuint& b : face_ubo_) b = 0;
  if (sphere_vao_) gl_.DeleteVertexArrays(1, &sphere_vao_);
  for (GLuint p : {env_program_, sphere_program_}) {
    if (p) gl_.DeleteProgram(p);
  }
  if (fbo_) gl_.DeleteFramebuffers(1, &fbo_);
  if (depth_rb_) gl_.DeleteRenderbuffers(1, &depth_rb_);
  if (cube_) gl_.DeleteTextures(1, &cube_);
  sphere_vbo_ = sphere_ibo_ = sphere_vao_ = env_program_ = sphere_program_ = 0;
  fbo_ = depth_rb_ = cube_ = 0;
}

std::int64_t ReflectionStage::bytes() const {
  const std::int64_t face = static_cast<std::int64_t>(size_) * size_;
  return 6 * face * 4 + (depth_rb_ != 0 ? face * 4 : 0);
}

void ReflectionStage::render_gpu_faces(int light_count) {
  const gl::Functions& gl = gl_;
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl.Viewport(0, 0, size_, size_);
  gl.UseProgram(env_program_);
  gl.Uniform3fv(u_env_ambient_, 1, glm::value_ptr(glm::vec3(scene_.ambient)));
  gl.Uniform1i(u_env_light_count_, light_count);
  gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, scene_.lights_ssbo);
  gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  gl.DepthMask(GL_TRUE);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.Disable(GL_BLEND);
  gl.Disable(GL_STENCIL_TEST);
  gl.CullFace(GL_BACK);
  gl.FrontFace(GL_CCW);
  gl.ClearColor(0.0f, 0.0f, 0.0f, 1.0f);
  for (int face = 0; face < 6; ++face) {
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0,
                            GL_TEXTURE_CUBE_MAP_POSITIVE_X + static_cast<GLenum>(face), cube_, 0);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl.BindBufferBase(GL_UNIFORM_BUFFER, 0, face_ubo_[face]);
    shadows::draw_scene(gl, scene_.geometry);
  }
  faces_gpu_ = 6;
}

void ReflectionStage::update(std::span<const PointLight> lights) {
  faces_gpu_ = 0;
  faces_uploaded_ = 0;
  if (level_ == 2) {
    render_gpu_faces(static_cast<int>(lights.size()));
  } else if (level_ == 1) {
    CpuCubeScene scene;
    scene.mesh = scene_.geometry.mesh;
    scene.objects = scene_.geometry.objects;
    scene.room_size = scene_.room_size;
    scene.lights = lights;
    scene.ambient = glm::vec3(scene_.ambient);
    cpu_->render(scene, centre_, staging_);
    gl_.BindTexture(GL_TEXTURE_CUBE_MAP, cube_);
    gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    const std::size_t face_bytes = static_cast<std::size_t>(size_) * size_ * 4;
    for (int f = 0; f < 6; ++f) {
      gl_.TexSubImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + static_cast<GLenum>(f), 0, 0, 0, size_, size_,
                        GL_RGBA, GL_UNSIGNED_BYTE, staging_.data() + static_cast<std::size_t>(f) * face_bytes);
    }
    gl_.BindTexture(GL_TEXTURE_CUBE_MAP, 0);
    faces_uploaded_ = 6;
  }
}

void ReflectionStage::draw_sphere(GLuint frame_ubo) {
  const gl::Functions& gl = gl_;
  gl.BindBufferBase(GL_UNIFORM_BUFFER, 0, frame_ubo);
  gl.UseProgram(sphere_program_);
  const glm::vec4 sphere(centre_, radius_);
  gl.Uniform4fv(u_sphere_, 1, glm::value_ptr(sphere));
  const float n = settings_.refraction_index, k = settings_.dispersion;
  const glm::vec3 eta(1.0f / (n - k), 1.0f / n, 1.0f / (n + k));
  gl.Uniform3fv(u_eta_, 1, glm::value_ptr(eta));
  gl.ActiveTexture(GL_TEXTURE0 + kEnvTextureUnit);
  gl.BindTexture(GL_TEXTURE_CUBE_MAP, cube_);
  gl.ActiveTexture(GL_TEXTURE0);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.DepthMask(GL_TRUE);
  gl.Disable(GL_BLEND);
  gl.Disable(GL_STENCIL_TEST);
  gl.Disable(GL_CULL_FACE);  // the camera may be inside it
  gl.BindVertexArray(sphere_vao_);
  gl.DrawElements(GL_TRIANGLES, sphere_index_count_, GL_UNSIGNED_INT, nullptr);
}

}  // namespace frameplan::render
