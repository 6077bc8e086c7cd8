#include "frameplan/render/particles/particle_renderer.h"

#include <algorithm>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "../gl_functions.h"
#include "../gl_program.h"
#include "frameplan/render/particles/gpu_particles.h"
#include "frameplan/render/platform.h"
#include "frameplan/sim/particles/particle_system.h"

namespace frameplan::render::particles {
namespace {

// Particles come from a std430 buffer of 32-byte records (gpu_particles.h); CPU batches are
// packed into the same layout. u_base is the first record of the pool.
constexpr const char* kCommon = R"glsl(
#version 450 core
struct Particle { vec4 position_age; vec4 velocity_ttl; };
layout(std430, binding = 0) readonly buffer Particles { Particle particles[]; };
uniform mat4 u_view_proj;
uniform vec3 u_right;
uniform vec3 u_up;
uniform vec3 u_eye;
uniform vec2 u_viewport;
uniform float u_size;
uniform uint u_base;
)glsl";

constexpr const char* kPointsBody = R"glsl(
void main() {
  vec3 p = particles[u_base + uint(gl_VertexID)].position_age.xyz;
  vec4 c = u_view_proj * vec4(p, 1.0);
  vec4 t = u_view_proj * vec4(p + u_up * u_size, 1.0);
  vec2 d = (t.xy / t.w - c.xy / c.w) * 0.5 * u_viewport;
  gl_PointSize = max(length(d), 1.0);
  gl_Position = c;
  v_shade = 1.0;
}
)glsl";

constexpr const char* kQuadsBody = R"glsl(
void main() {
  vec3 p = particles[u_base + uint(gl_InstanceID)].position_age.xyz;
  vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1)) * 2.0 - 1.0;
  vec3 w = p + (u_right * corner.x + u_up * corner.y) * (0.5 * u_size);
  gl_Position = u_view_proj * vec4(w, 1.0);
  v_shade = 1.0;
}
)glsl";

constexpr const char* kMeshesBody = R"glsl(
const vec3 kAxis[6] = vec3[6](vec3(1, 0, 0), vec3(-1, 0, 0), vec3(0, 1, 0), vec3(0, -1, 0),
                              vec3(0, 0, 1), vec3(0, 0, -1));
void main() {
  vec3 p = particles[u_base + uint(gl_InstanceID)].position_age.xyz;
  // Face f (0..7) of the octahedron: signs of x, y, z from its bits.
  int f = gl_VertexID / 3;
  int k = gl_VertexID % 3;
  vec3 s = vec3((f & 1) != 0 ? -1.0 : 1.0, (f & 2) != 0 ? -1.0 : 1.0, (f & 4) != 0 ? -1.0 : 1.0);
  vec3 corner = k == 0 ? vec3(s.x, 0, 0) : (k == 1 ? vec3(0, s.y, 0) : vec3(0, 0, s.z));
  vec3 n = normalize(s);
  vec3 w = p + corner * (0.5 * u_size);
  vec3 to_eye = normalize(u_eye - w);
  v_shade = 0.35 + 0.65 * abs(dot(n, to_eye));
  gl_Position = u_view_proj * vec4(w, 1.0);
}
)glsl";

constexpr const char* kFragment = R"glsl(
#version 450 core
in float v_shade;
uniform vec4 u_color;
out vec4 o_color;
void main() { o_color = vec4(u_color.rgb * v_shade, u_color.a); }
)glsl";

std::string vertex_source(const char* body) {
  return std::string(kCommon) + "out float v_shade;\n" + body;
}

struct Record {
  float position_age[4];
  float velocity_ttl[4];
};

}  // namespace

std::string_view to_string(ParticleDrawMode mode) {
  switch (mode) {
    case ParticleDrawMode::kPoints: return "points";
    case ParticleDrawMode::kQuads: return "quads";
    case ParticleDrawMode::kMeshes: return "meshes";
  }
  return "points";
}

struct ParticleRenderer::Impl {
  Platform* platform = nullptr;
  int width = 0, height = 0;
  GLuint programs[3] = {0, 0, 0};
  GLuint vao = 0;
  GLuint staging = 0;
  std::size_t staging_capacity = 0;
  std::vector<Record> packed;
  ParticleDrawCounters counters;

  struct Frame {
    glm::mat4 view_proj;
    glm::vec3 right, up, eye;
  };

  const gl::Functions& gl() const { return platform->gl(); }

  void release() {
    if (platform == nullptr) return;
    platform->make_current();
    const gl::Functions& g = gl();
    for (GLuint& p : programs) {
      if (p != 0) g.DeleteProgram(p);
      p = 0;
    }
    if (vao != 0) g.DeleteVertexArrays(1, &vao);
    if (staging != 0) g.DeleteBuffers(1, &staging);
    vao = staging = 0;
    staging_capacity = 0;
  }

  static Frame frame_for(const glm::mat4& view_proj, const glm::vec3& eye) {
    // The view plane's right and up directions: unproject the screen centre and a step
    // along x and y at mid depth.
    const glm::mat4 inv = glm::inverse(view_proj);
    auto unproject = [&](float x, float y) {
      const glm::vec4 v = inv * glm::vec4(x, y, 0.5f, 1.0f);
      return glm::vec3(v) / v.w;
    };
    const glm::vec3 c = unproject(0.0f, 0.0f);
    return {view_proj, glm::normalize(unproject(0.1f, 0.0f) - c), glm::normalize(unproject(0.0f, 0.1f) - c), eye};
  }

  void begin(unsigned int framebuffer, ParticleDrawMode mode, const Frame& f) {
    if (platform == nullptr) throw std::logic_error("particle renderer: draw before setup");
    platform->make_current();
    const gl::Functions& g = gl();
    g.BindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    g.Viewport(0, 0, width, height);
    g.BindVertexArray(vao);
    g.Enable(GL_DEPTH_TEST);
    g.DepthFunc(GL_LEQUAL);
    g.Disable(GL_CULL_FACE);
    if (mode == ParticleDrawMode::kMeshes) {
      g.DepthMask(GL_TRUE);
      g.Disable(GL_BLEND);
    } else {
      g.DepthMask(GL_FALSE);
      g.Enable(GL_BLEND);
      g.BlendEquation(GL_FUNC_ADD);
      g.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    }
    if (mode == ParticleDrawMode::kPoints) g.Enable(GL_PROGRAM_POINT_SIZE);
    const GLuint program = programs[static_cast<int>(mode)];
    g.UseProgram(program);
    g.UniformMatrix4fv(g.GetUniformLocation(program, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(f.view_proj));
    auto set3 = [&](const char* name, const glm::vec3& v) {
      const GLint l = g.GetUniformLocation(program, name);
      if (l >= 0) g.Uniform3f(l, v.x, v.y, v.z);
    };
    set3("u_right", f.right);
    set3("u_up", f.up);
    set3("u_eye", f.eye);
    const GLint vp = g.GetUniformLocation(program, "u_viewport");
    const float viewport[2] = {static_cast<float>(width), static_cast<float>(height)};
    if (vp >= 0) g.Uniform2fv(vp, 1, viewport);
  }

  void pool(ParticleDrawMode mode, GLuint buffer, std::size_t base, std::size_t count, float size, float alpha,
            const float* color) {
    if (count == 0) return;
    const gl::Functions& g = gl();
    const GLuint program = programs[static_cast<int>(mode)];
    g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, buffer);
    g.Uniform1f(g.GetUniformLocation(program, "u_size"), size);
    g.Uniform1ui(g.GetUniformLocation(program, "u_base"), static_cast<GLuint>(base));
    const float c[4] = {color[0], color[1], color[2], mode == ParticleDrawMode::kMeshes ? 1.0f : alpha};
    g.Uniform4fv(g.GetUniformLocation(program, "u_color"), 1, c);
    const auto n = static_cast<GLsizei>(count);
    switch (mode) {
      case ParticleDrawMode::kPoints: g.DrawArrays(GL_POINTS, 0, n); break;
      case ParticleDrawMode::kQuads: g.DrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, n); break;
      case ParticleDrawMode::kMeshes: g.DrawArraysInstanced(GL_TRIANGLES, 0, 24, n); break;
    }
    counters.particles_drawn += count;
    ++counters.draw_calls;
  }

  void end(ParticleDrawMode mode) {
    const gl::Functions& g = gl();
    if (mode == ParticleDrawMode::kPoints) g.Disable(GL_PROGRAM_POINT_SIZE);
    g.DepthMask(GL_TRUE);
    g.Disable(GL_BLEND);
    g.BindVertexArray(0);
    g.UseProgram(0);
  }

  // Packs a CPU batch into the staging buffer (grown by doubling, never shrunk).
  void upload(const ParticleBatch& b) {
    packed.resize(b.count);
    for (std::size_t i = 0; i < b.count; ++i) packed[i] = {{b.px[i], b.py[i], b.pz[i], 0.0f}, {0, 0, 0, 0}};
    const gl::Functions& g = gl();
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, staging);
    if (b.count > staging_capacity) {
      staging_capacity = std::max<std::size_t>(b.count, 2 * staging_capacity);
      g.BufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(staging_capacity * sizeof(Record)), nullptr,
                   GL_STREAM_DRAW);
    }
    g.BufferSubData(GL_SHADER_STORAGE_BUFFER, 0, static_cast<GLsizeiptr>(b.count * sizeof(Record)), packed.data());
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
  }
};

ParticleRenderer::ParticleRenderer() : impl_(std::make_unique<Impl>()) {}
ParticleRenderer::~ParticleRenderer() { impl_->release(); }

void ParticleRenderer::setup(Platform& platform, int width, int height) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("particle renderer: size must be positive, got " + std::to_string(width) + "x" +
                                std::to_string(height));
  }
  Impl& m = *impl_;
  m.release();
  m.platform = &platform;
  m.width = width;
  m.height = height;
  platform.make_current();
  const gl::Functions& g = platform.gl();
  const char* bodies[3] = {kPointsBody, kQuadsBody, kMeshesBody};
  const char* names[3] = {"particles points", "particles quads", "particles meshes"};
  try {
    for (int k = 0; k < 3; ++k) {
      const std::string vs = vertex_source(bodies[k]);
      m.programs[k] = build_program(g, vs.c_str(), kFragment, names[k]);
    }
  } catch (...) {
    m.release();
    m.platform = nullptr;
    throw;
  }
  g.GenVertexArrays(1, &m.vao);
  g.GenBuffers(1, &m.staging);
}

bool ParticleRenderer::ready() const { return impl_->platform != nullptr; }

void ParticleRenderer::draw(unsigned int framebuffer, const glm::mat4& view_proj, const glm::vec3& eye,
                            ParticleDrawMode mode, const ParticleBatch& batch) {
  Impl& m = *impl_;
  m.begin(framebuffer, mode, Impl::frame_for(view_proj, eye));
  if (batch.count > 0) {
    m.upload(batch);
    m.pool(mode, m.staging, 0, batch.count, batch.size_m, batch.alpha, batch.color);
  }
  m.end(mode);
}

void ParticleRenderer::draw(unsigned int framebuffer, const glm::mat4& view_proj, const glm::vec3& eye,
                            ParticleDrawMode mode, const sim::particles::ParticleSystem& system) {
  Impl& m = *impl_;
  const Impl::Frame f = Impl::frame_for(view_proj, eye);
  m.begin(framebuffer, mode, f);
  for (std::size_t k = 0; k < system.emitter_count(); ++k) {
    const sim::particles::ParticlePool& p = system.pool(k);
    if (p.size() == 0) continue;
    ParticleBatch b{p.px.data(), p.py.data(), p.pz.data(), p.size(), p.size_m, p.alpha,
                    {p.emitter.color[0], p.emitter.color[1], p.emitter.color[2]}};
    m.upload(b);
    m.pool(mode, m.staging, 0, b.count, b.size_m, b.alpha, b.color);
  }
  m.end(mode);
}

void ParticleRenderer::draw(unsigned int framebuffer, const glm::mat4& view_proj, const glm::vec3& eye,
                            ParticleDrawMode mode, const GpuParticleSystem& system) {
  Impl& m = *impl_;
  m.begin(framebuffer, mode, Impl::frame_for(view_proj, eye));
  const GLuint buffer = system.particle_buffer();
  for (std::size_t k = 0; k < system.emitter_count(); ++k) {
    const sim::particles::ParticlePool& p = system.pool_info(k);
    m.pool(mode, buffer, system.first_slot(k), system.count(k), p.size_m, p.alpha, p.emitter.color);
  }
  m.end(mode);
}

const ParticleDrawCounters& ParticleRenderer::counters() const { return impl_->counters; }
void ParticleRenderer::reset_counters() { impl_->counters = ParticleDrawCounters{}; }

}  // namespace frameplan::render::particles
