#include "frameplan/render/particles/gpu_particles.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "../compute_program.h"
#include "../gl_functions.h"
#include "frameplan/render/platform.h"

namespace frameplan::render::particles {
namespace {

namespace sp = sim::particles;

constexpr std::size_t kLocal = 256;

// Binding points: 0 source particles, 1 destination particles, 2 source ids,
// 3 destination ids, 4 live counters (one per pool).
constexpr const char* kUpdateShader = R"glsl(
#version 430 core
layout(local_size_x = 256) in;
struct Particle { vec4 position_age; vec4 velocity_ttl; };
layout(std430, binding = 0) readonly buffer Src { Particle src[]; };
layout(std430, binding = 1) writeonly buffer Dst { Particle dst[]; };
layout(std430, binding = 2) readonly buffer SrcId { uint src_id[]; };
layout(std430, binding = 3) writeonly buffer DstId { uint dst_id[]; };
layout(std430, binding = 4) buffer Live { uint live[]; };
uniform uint u_base;
uniform uint u_count;
uniform uint u_pool;
uniform float u_dt;
uniform vec3 u_half_at2;  // a dt^2 / 2, computed in float as the CPU kernel does
uniform vec3 u_dv;        // a dt
uniform uint u_collide;
uniform float u_lim;      // half room - particle radius
uniform float u_restitution;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_count) return;
  Particle q = src[u_base + i];
  precise vec3 step_p = fma(q.velocity_ttl.xyz, vec3(u_dt), u_half_at2);
  precise vec3 p = q.position_age.xyz + step_p;
  vec3 v = q.velocity_ttl.xyz + u_dv;
  float age = q.position_age.w + u_dt;
  if (u_collide != 0u) {
    for (int a = 0; a < 3; ++a) {
      float over_hi = p[a] - u_lim;
      float over_lo = -u_lim - p[a];
      bool hi = over_hi > 0.0;
      bool lo = over_lo > 0.0;
      p[a] = hi ? u_lim - over_hi : (lo ? -u_lim + over_lo : p[a]);
      v[a] = ((hi && v[a] > 0.0) || (lo && v[a] < 0.0)) ? -u_restitution * v[a] : v[a];
    }
  }
  if (age >= q.velocity_ttl.w) return;  // dead: not copied
  uint k = atomicAdd(live[u_pool], 1u);
  dst[u_base + k] = Particle(vec4(p, age), vec4(v, q.velocity_ttl.w));
  dst_id[u_base + k] = src_id[u_base + i];
}
)glsl";

struct GpuParticle {
  float position_age[4];
  float velocity_ttl[4];
};
static_assert(sizeof(GpuParticle) == 32);

}  // namespace

struct GpuParticleSystem::Impl {
  Platform* platform = nullptr;
  sp::ParticleSettings settings;
  std::vector<sp::ParticlePool> pools;
  std::vector<double> carry;
  std::vector<sim::SplitMix64> rngs;
  std::vector<std::size_t> base, live;
  sp::ParticleCounters counters;
  double time = 0.0;
  std::uint32_t next_id = 0;
  bool started = false;
  std::size_t capacity = 0;
  GLuint program = 0;
  GLuint particles[2] = {0, 0}, ids[2] = {0, 0}, live_buffer = 0;
  int current = 0;
  std::vector<GpuParticle> staging;
  std::vector<std::uint32_t> staging_ids;
  struct {
    GLint base, count, pool, dt, half_at2, dv, collide, lim, restitution;
  } loc{};

  const gl::Functions& gl() const { return platform->gl(); }

  void allocate() {
    const gl::Functions& g = gl();
    base.assign(pools.size(), 0);
    live.assign(pools.size(), 0);
    capacity = 0;
    for (std::size_t k = 0; k < pools.size(); ++k) {
      base[k] = capacity;
      capacity += pools[k].max_particles;
    }
    const std::size_t slots = std::max<std::size_t>(capacity, 1);
    g.GenBuffers(2, particles);
    g.GenBuffers(2, ids);
    g.GenBuffers(1, &live_buffer);
    for (int b = 0; b < 2; ++b) {
      g.BindBuffer(GL_SHADER_STORAGE_BUFFER, particles[b]);
      g.BufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(slots * sizeof(GpuParticle)), nullptr,
                   GL_DYNAMIC_COPY);
      g.BindBuffer(GL_SHADER_STORAGE_BUFFER, ids[b]);
      g.BufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(slots * sizeof(std::uint32_t)), nullptr,
                   GL_DYNAMIC_COPY);
    }
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, live_buffer);
    g.BufferData(GL_SHADER_STORAGE_BUFFER,
                 static_cast<GLsizeiptr>(std::max<std::size_t>(pools.size(), 1) * sizeof(std::uint32_t)), nullptr,
                 GL_DYNAMIC_COPY);
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    if (g.GetError() != GL_NO_ERROR) {
      throw std::runtime_error("gpu particles: cannot allocate storage for " + std::to_string(capacity) +
                               " particles");
    }
  }

  // Spawns into the current buffer after the live particles (the CPU path's order and ids).
  void spawn(std::size_t k, double dt, bool first) {
    sp::ParticlePool& p = pools[k];
    const sp::EmitterSettings& e = p.emitter;
    carry[k] += p.rate_per_s * dt;
    auto wanted = static_cast<std::size_t>(std::floor(carry[k]));
    carry[k] -= static_cast<double>(wanted);
    if (first) wanted += static_cast<std::size_t>(p.burst);
    const std::size_t room = p.max_particles > live[k] ? p.max_particles - live[k] : 0;
    const std::size_t n = std::min(wanted, room);
    if (n == 0) return;
    const sim::Vec3 origin = e.position_m + e.emitter_velocity_mps * time;
    staging.resize(n);
    staging_ids.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const sp::SpawnSample s = sp::sample_spawn(e, origin, rngs[k]);
      staging[i] = {{static_cast<float>(s.position_m.x), static_cast<float>(s.position_m.y),
                     static_cast<float>(s.position_m.z), 0.0f},
                    {static_cast<float>(s.velocity_mps.x), static_cast<float>(s.velocity_mps.y),
                     static_cast<float>(s.velocity_mps.z), static_cast<float>(s.ttl_s)}};
      staging_ids[i] = next_id++;
    }
    const gl::Functions& g = gl();
    const std::size_t first_slot = base[k] + live[k];
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, particles[current]);
    g.BufferSubData(GL_SHADER_STORAGE_BUFFER, static_cast<GLintptr>(first_slot * sizeof(GpuParticle)),
                    static_cast<GLsizeiptr>(n * sizeof(GpuParticle)), staging.data());
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, ids[current]);
    g.BufferSubData(GL_SHADER_STORAGE_BUFFER, static_cast<GLintptr>(first_slot * sizeof(std::uint32_t)),
                    static_cast<GLsizeiptr>(n * sizeof(std::uint32_t)), staging_ids.data());
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    live[k] += n;
    counters.spawned += n;
  }

  void update(double dt) {
    const gl::Functions& g = gl();
    const int next = 1 - current;
    std::vector<std::uint32_t> zeros(pools.size(), 0);
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, live_buffer);
    g.BufferSubData(GL_SHADER_STORAGE_BUFFER, 0, static_cast<GLsizeiptr>(zeros.size() * sizeof(std::uint32_t)),
                    zeros.data());
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    g.UseProgram(program);
    g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, particles[current]);
    g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, particles[next]);
    g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, ids[current]);
    g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, ids[next]);
    g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, live_buffer);
    const float fdt = static_cast<float>(dt);
    const float half_room = static_cast<float>(0.5 * settings.room_size_m);
    std::size_t before = 0;
    for (std::size_t k = 0; k < pools.size(); ++k) {
      before += live[k];
      if (live[k] == 0) continue;
      const sp::ParticlePool& p = pools[k];
      const float ax = static_cast<float>(p.emitter.acceleration_mps2.x);
      const float ay = static_cast<float>(p.emitter.acceleration_mps2.y);
      const float az = static_cast<float>(p.emitter.acceleration_mps2.z);
      g.Uniform1ui(loc.base, static_cast<GLuint>(base[k]));
      g.Uniform1ui(loc.count, static_cast<GLuint>(live[k]));
      g.Uniform1ui(loc.pool, static_cast<GLuint>(k));
      g.Uniform1f(loc.dt, fdt);
      g.Uniform3f(loc.half_at2, 0.5f * ax * fdt * fdt, 0.5f * ay * fdt * fdt, 0.5f * az * fdt * fdt);
      g.Uniform3f(loc.dv, ax * fdt, ay * fdt, az * fdt);
      g.Uniform1ui(loc.collide, p.emitter.collide_with_room ? 1u : 0u);
      g.Uniform1f(loc.lim, half_room - 0.5f * p.size_m);
      g.Uniform1f(loc.restitution, static_cast<float>(p.emitter.restitution));
      g.DispatchCompute(groups_for(live[k], kLocal), 1, 1);
    }
    g.MemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    std::vector<std::uint32_t> after(pools.size(), 0);
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, live_buffer);
    g.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, static_cast<GLsizeiptr>(after.size() * sizeof(std::uint32_t)),
                       after.data());
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    std::size_t survivors = 0;
    for (std::size_t k = 0; k < pools.size(); ++k) {
      live[k] = after[k];
      survivors += after[k];
    }
    counters.updated += before;
    counters.died += before - survivors;
    current = next;
  }
};

GpuParticleSystem::GpuParticleSystem(Platform& platform, const sp::ParticleSettings& settings)
    : impl_(std::make_unique<Impl>()) {
  settings.check();
  impl_->platform = &platform;
  impl_->settings = settings;
  platform.make_current();
  const gl::Functions& g = platform.gl();
  impl_->program = build_compute_program(g, kUpdateShader, "gpu particles update");
  auto& l = impl_->loc;
  const GLuint pr = impl_->program;
  const char* name = "gpu particles update";
  l.base = uniform(g, pr, "u_base", name);
  l.count = uniform(g, pr, "u_count", name);
  l.pool = uniform(g, pr, "u_pool", name);
  l.dt = uniform(g, pr, "u_dt", name);
  l.half_at2 = uniform(g, pr, "u_half_at2", name);
  l.dv = uniform(g, pr, "u_dv", name);
  l.collide = uniform(g, pr, "u_collide", name);
  l.lim = uniform(g, pr, "u_lim", name);
  l.restitution = uniform(g, pr, "u_restitution", name);
}

GpuParticleSystem::~GpuParticleSystem() {
  Impl& m = *impl_;
  m.platform->make_current();
  const gl::Functions& g = m.gl();
  if (m.started) {
    g.DeleteBuffers(2, m.particles);
    g.DeleteBuffers(2, m.ids);
    g.DeleteBuffers(1, &m.live_buffer);
  }
  g.DeleteProgram(m.program);
}

std::size_t GpuParticleSystem::add_emitter(const sp::EmitterSettings& emitter) {
  Impl& m = *impl_;
  if (m.started) throw std::logic_error("gpu particles: add emitters before the first step");
  m.pools.push_back(sp::make_pool(m.settings.level, emitter));
  m.carry.push_back(0.0);
  m.rngs.emplace_back(sp::emitter_seed(m.settings.seed, m.pools.size() - 1));
  return m.pools.size() - 1;
}

void GpuParticleSystem::step(double dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) {
    throw std::invalid_argument("gpu particle step: dt must be finite and positive, got " + std::to_string(dt_s));
  }
  Impl& m = *impl_;
  const bool first = !m.started;
  if (first) {
    m.allocate();
    m.started = true;
  }
  for (std::size_t k = 0; k < m.pools.size(); ++k) m.spawn(k, dt_s, first);
  m.update(dt_s);
  m.time += dt_s;
  ++m.counters.steps;
}

std::size_t GpuParticleSystem::count() const {
  std::size_t n = 0;
  for (std::size_t v : impl_->live) n += v;
  return n;
}
std::size_t GpuParticleSystem::count(std::size_t emitter) const {
  if (emitter >= impl_->pools.size()) throw std::out_of_range("gpu particles: no emitter " + std::to_string(emitter));
  return impl_->started ? impl_->live[emitter] : 0;
}
std::size_t GpuParticleSystem::emitter_count() const { return impl_->pools.size(); }
const sp::ParticlePool& GpuParticleSystem::pool_info(std::size_t emitter) const { return impl_->pools.at(emitter); }
const sp::ParticleCounters& GpuParticleSystem::counters() const { return impl_->counters; }
double GpuParticleSystem::time_s() const { return impl_->time; }
unsigned int GpuParticleSystem::particle_buffer() const {
  return impl_->started ? impl_->particles[impl_->current] : 0u;
}
std::size_t GpuParticleSystem::first_slot(std::size_t emitter) const {
  if (emitter >= impl_->pools.size()) throw std::out_of_range("gpu particles: no emitter " + std::to_string(emitter));
  return impl_->started ? impl_->base[emitter] : 0;
}
std::size_t GpuParticleSystem::capacity() const { return impl_->capacity; }

void GpuParticleSystem::read_back(std::size_t emitter, sp::ParticlePool* out) const {
  const Impl& m = *impl_;
  *out = m.pools.at(emitter);
  const std::size_t n = count(emitter);
  std::vector<GpuParticle> data(n);
  std::vector<std::uint32_t> id(n);
  if (n > 0) {
    m.platform->make_current();
    const gl::Functions& g = m.gl();
    const std::size_t first = m.base[emitter];
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, m.particles[m.current]);
    g.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, static_cast<GLintptr>(first * sizeof(GpuParticle)),
                       static_cast<GLsizeiptr>(n * sizeof(GpuParticle)), data.data());
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, m.ids[m.current]);
    g.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, static_cast<GLintptr>(first * sizeof(std::uint32_t)),
                       static_cast<GLsizeiptr>(n * sizeof(std::uint32_t)), id.data());
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
  }
  for (auto* a : {&out->px, &out->py, &out->pz, &out->vx, &out->vy, &out->vz, &out->age, &out->ttl}) a->resize(n);
  out->id = std::move(id);
  for (std::size_t i = 0; i < n; ++i) {
    out->px[i] = data[i].position_age[0];
    out->py[i] = data[i].position_age[1];
    out->pz[i] = data[i].position_age[2];
    out->age[i] = data[i].position_age[3];
    out->vx[i] = data[i].velocity_ttl[0];
    out->vy[i] = data[i].velocity_ttl[1];
    out->vz[i] = data[i].velocity_ttl[2];
    out->ttl[i] = data[i].velocity_ttl[3];
  }
}

}  // namespace frameplan::render::particles
