#include "frameplan/render/gpu_stream_triad.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "compute_program.h"
#include "frameplan/render/platform.h"
#include "gl_functions.h"

namespace frameplan::render {
namespace {

constexpr std::size_t kLocal = 256;
constexpr std::size_t kMaxGroupsX = 65535;

constexpr const char* kTriad = R"glsl(
#version 430 core
layout(local_size_x = 256) in;
layout(std430, binding = 0) writeonly buffer A { float a[]; };
layout(std430, binding = 1) readonly buffer B { float b[]; };
layout(std430, binding = 2) readonly buffer C { float c[]; };
uniform uint u_n;
uniform uint u_row;  // invocations per row of groups
uniform float u_s;
void main() {
  uint i = gl_GlobalInvocationID.y * u_row + gl_GlobalInvocationID.x;
  if (i < u_n) a[i] = b[i] + u_s * c[i];
}
)glsl";

}  // namespace

struct GpuStreamTriad::Impl {
  Platform* platform = nullptr;
  std::size_t n = 0;
  GLuint program = 0;
  GLuint buffers[3] = {0, 0, 0};
  GLint loc_n = -1, loc_row = -1, loc_s = -1;
};

GpuStreamTriad::GpuStreamTriad(Platform& platform, std::size_t elements) : impl_(std::make_unique<Impl>()) {
  if (elements == 0) throw std::invalid_argument("gpu stream triad: elements must be positive");
  Impl& m = *impl_;
  m.platform = &platform;
  m.n = elements;
  platform.make_current();
  const gl::Functions& g = platform.gl();
  m.program = build_compute_program(g, kTriad, "stream triad");
  m.loc_n = uniform(g, m.program, "u_n", "stream triad");
  m.loc_row = uniform(g, m.program, "u_row", "stream triad");
  m.loc_s = uniform(g, m.program, "u_s", "stream triad");
  g.GenBuffers(3, m.buffers);
  for (int k = 0; k < 3; ++k) {
    const std::vector<float> init(elements, static_cast<float>(k));
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, m.buffers[k]);
    g.BufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(elements * sizeof(float)), init.data(),
                 GL_DYNAMIC_COPY);
  }
  g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
  if (g.GetError() != GL_NO_ERROR) {
    throw std::runtime_error("gpu stream triad: cannot allocate 3 x " + std::to_string(elements) + " floats");
  }
}

GpuStreamTriad::~GpuStreamTriad() {
  impl_->platform->make_current();
  const gl::Functions& g = impl_->platform->gl();
  g.DeleteBuffers(3, impl_->buffers);
  g.DeleteProgram(impl_->program);
}

void GpuStreamTriad::run(float s) {
  Impl& m = *impl_;
  m.platform->make_current();
  const gl::Functions& g = m.platform->gl();
  g.UseProgram(m.program);
  const std::size_t groups = groups_for(m.n, kLocal);
  const std::size_t gx = std::min(groups, kMaxGroupsX);
  const std::size_t gy = (groups + gx - 1) / gx;
  g.Uniform1ui(m.loc_n, static_cast<GLuint>(m.n));
  g.Uniform1ui(m.loc_row, static_cast<GLuint>(gx * kLocal));
  g.Uniform1f(m.loc_s, s);
  for (int k = 0; k < 3; ++k) g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, static_cast<GLuint>(k), m.buffers[k]);
  g.DispatchCompute(static_cast<GLuint>(gx), static_cast<GLuint>(gy), 1);
  g.MemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  g.Finish();
  g.UseProgram(0);
}

float GpuStreamTriad::element(std::size_t i) const {
  if (i >= impl_->n) throw std::out_of_range("gpu stream triad: element " + std::to_string(i));
  impl_->platform->make_current();
  const gl::Functions& g = impl_->platform->gl();
  float v = 0.0f;
  g.BindBuffer(GL_SHADER_STORAGE_BUFFER, impl_->buffers[0]);
  g.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, static_cast<GLintptr>(i * sizeof(float)), sizeof(float), &v);
  g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
  return v;
}

std::size_t GpuStreamTriad::elements() const { return impl_->n; }

}  // namespace frameplan::render
