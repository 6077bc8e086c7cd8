#include "frameplan/render/physics/gpu_world.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>

#include "../compute_program.h"
#include "../gl_functions.h"
#include "frameplan/render/platform.h"
#include "physics_glsl.h"

namespace frameplan::render::physics {
namespace {

namespace sph = sim::physics;

constexpr std::size_t kLocal = 64;
constexpr std::size_t kScanLocal = 1024;
constexpr int kBodyConstVec4 = 4;
constexpr int kBodyStateVec4 = 5;
constexpr int kContactVec4 = 8;

// The kernels' GLSL: render/src/physics/glsl/<kernel>.comp, embedded at build time
// (cmake/EmbedGlsl.cmake). common.comp follows "#version" and the #defines of
// common_source(); every other kernel follows common.comp.
using glsl::kCommon;
using glsl::kContacts;
using glsl::kForces;
using glsl::kIntegrate;
using glsl::kOffCommit;
using glsl::kOffMove;
using glsl::kOffRules;
using glsl::kPrepare;
using glsl::kScan;
using glsl::kScatter;
using glsl::kSolve;
using glsl::kSortBuckets;

enum Kernel { kKForces, kKScan, kKScatter, kKSort, kKContacts, kKPrepare, kKSolve, kKIntegrate, kKOffMove, kKOffRules,
              kKOffCommit, kKernelCount };

struct Float4 {
  float x, y, z, w;
};

// HAS_BOXES 0 compiles every box path out: llvmpipe runs both sides of a branch that
// differs between lanes, so sphere-only scenes would otherwise pay for the box code.
std::string common_source(bool has_boxes) {
  return "#version 430 core\n#define MAX_CONTACTS " + std::to_string(kGpuMaxContactsPerBody) +
         "\n#define HAS_BOXES " + (has_boxes ? "1" : "0") + "\n" + kCommon;
}

}  // namespace

struct GpuWorld::Impl {
  Platform* platform = nullptr;
  sph::PhysicsSettings s;
  sph::LevelPlan plan;
  GpuWorldOptions options;
  std::size_t n = 0;
  std::size_t buckets = 1024;
  std::size_t large_count = 0;
  int cells = 1;
  float cell = 1.0f, rmax = 0.0f;
  double time = 0.0;
  GpuWorkCounters counters;
  std::vector<double> mass;
  std::vector<sim::Vec3> inertia;  // body frame, principal
  std::vector<std::uint8_t> large;
  GLuint programs[kKernelCount] = {};
  // Buffers at the bindings of kCommon.
  enum { kConsts, kStates, kCounts, kStarts, kFill, kSorted, kCells, kContacts, kContactCounts, kVelA, kVelB,
         kLarge, kBufferCount };
  GLuint buffers[kBufferCount] = {};

  const gl::Functions& gl() const { return platform->gl(); }

  void set_uniforms(GLuint program, double h) const {
    const gl::Functions& g = gl();
    auto u1ui = [&](const char* name, GLuint v) {
      const GLint l = g.GetUniformLocation(program, name);
      if (l >= 0) g.Uniform1ui(l, v);
    };
    auto u1f = [&](const char* name, double v) {
      const GLint l = g.GetUniformLocation(program, name);
      if (l >= 0) g.Uniform1f(l, static_cast<float>(v));
    };
    auto u3f = [&](const char* name, const sim::Vec3& v) {
      const GLint l = g.GetUniformLocation(program, name);
      if (l >= 0) g.Uniform3f(l, static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z));
    };
    u1ui("u_n", static_cast<GLuint>(n));
    u1ui("u_buckets", static_cast<GLuint>(buckets));
    u1f("u_h", h);
    u3f("u_gravity", s.gravity_mps2);
    const double g_len = length(s.gravity_mps2);
    u3f("u_up", g_len > 0.0 ? s.gravity_mps2 * (-1.0 / g_len) : sim::Vec3{});
    u1f("u_half", 0.5 * s.room_size_m);
    u1f("u_cell", cell);
    const GLint lc = g.GetUniformLocation(program, "u_cells");
    if (lc >= 0) g.Uniform1i(lc, cells);
    u1f("u_rmax", rmax);
    u1f("u_slop", s.linear_slop_m);
    u1ui("u_spec", plan.speculative_contacts ? 1u : 0u);
    u1f("u_beta", s.position_correction);
    u1f("u_bounce", s.bounce_threshold_mps);
    u1f("u_static_speed", s.static_friction_speed_mps);
    u1ui("u_walls", s.room_walls ? 1u : 0u);
    u1ui("u_large", static_cast<GLuint>(large_count));
    u1ui("u_shock", 0u);
    u1ui("u_rest", 0u);
  }

  // Uniform values live in the program objects: all are set once (set_uniforms), the
  // sub-step length only when it changes, the shock flag per sweep.
  GLint h_location[kKernelCount] = {};
  double last_h[kKernelCount] = {};
  GLint shock_location = -1;
  bool last_shock = false;
  GLint rest_location = -1;
  GLuint last_rest = 0;

  void dispatch(Kernel k, std::size_t items, std::size_t local, double h) {
    const gl::Functions& g = gl();
    g.UseProgram(programs[k]);
    if (h != last_h[k] && h_location[k] >= 0) {
      g.Uniform1f(h_location[k], static_cast<float>(h));
      last_h[k] = h;
    }
    g.DispatchCompute(groups_for(items, local), 1, 1);
    g.MemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    ++counters.dispatches;
  }

  void set_shock(bool on) {
    if (on == last_shock || shock_location < 0) return;
    const gl::Functions& g = gl();
    g.UseProgram(programs[kKSolve]);
    g.Uniform1ui(shock_location, on ? 1u : 0u);
    last_shock = on;
  }

  void set_rest(GLuint bits) {
    if (bits == last_rest || rest_location < 0) return;
    const gl::Functions& g = gl();
    g.UseProgram(programs[kKSolve]);
    g.Uniform1ui(rest_location, bits);
    last_rest = bits;
  }

  void bind_velocities(bool a_is_source) const {
    const gl::Functions& g = gl();
    g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 9, buffers[a_is_source ? kVelA : kVelB]);
    g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 10, buffers[a_is_source ? kVelB : kVelA]);
  }

  void bind_all() const {
    const gl::Functions& g = gl();
    for (int b = 0; b < kVelA; ++b) g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, static_cast<GLuint>(b), buffers[b]);
    g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 11, buffers[kLarge]);
  }

  void clear_grid() const {
    const gl::Functions& g = gl();
    for (int b : {kCounts, kFill}) {
      g.BindBuffer(GL_SHADER_STORAGE_BUFFER, buffers[b]);
      g.ClearBufferData(GL_SHADER_STORAGE_BUFFER, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, nullptr);
    }
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, buffers[kContactCounts]);
    g.ClearBufferData(GL_SHADER_STORAGE_BUFFER, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, nullptr);
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
  }

  void build_grid(double h) {
    dispatch(kKScan, kScanLocal, kScanLocal, h);
    dispatch(kKScatter, n, kLocal, h);
    dispatch(kKSort, buckets, kLocal, h);
  }

  void substep(double h) {
    clear_grid();
    bind_all();
    dispatch(kKForces, n, kLocal, h);
    build_grid(h);
    dispatch(kKContacts, n, kLocal, h);
    bind_velocities(false);  // prepare writes the seed velocities into A (binding 10)
    dispatch(kKPrepare, n, kLocal, h);
    // Shock sweeps: the second half of the iterations, as on the CPU (world.cpp).
    const int iters = plan.velocity_iterations;
    const bool shock = options.shock_propagation && length(s.gravity_mps2) > 0.0 && iters > 1;
    const int shock_from = iters - std::max(1, iters / 2);
    // The rebound impulses: kept in the last two-sided sweep, applied in the last sweep.
    const int last_two_sided = shock ? shock_from - 1 : iters - 1;
    bool a_source = true;
    for (int it = 0; it < iters; ++it) {
      set_shock(shock && it >= shock_from);
      set_rest((it == last_two_sided ? 1u : 0u) | (it == iters - 1 ? 2u : 0u));
      bind_velocities(a_source);
      dispatch(kKSolve, n, kLocal, h);
      a_source = !a_source;
    }
    bind_velocities(a_source);
    dispatch(kKIntegrate, n, kLocal, h);
    counters.body_updates += n;
    ++counters.substeps;
  }

  void off_step(double dt) {
    clear_grid();
    bind_all();
    dispatch(kKOffMove, n, kLocal, dt);
    build_grid(dt);
    bind_velocities(false);
    dispatch(kKOffRules, n, kLocal, dt);
    bind_velocities(true);
    dispatch(kKOffCommit, n, kLocal, dt);
    counters.body_updates += n;
    ++counters.substeps;
  }

  std::vector<float> read_floats(int buffer, std::size_t floats) const {
    std::vector<float> raw(floats);
    if (floats > 0) {
      platform->make_current();
      const gl::Functions& g = gl();
      g.BindBuffer(GL_SHADER_STORAGE_BUFFER, buffers[buffer]);
      g.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, static_cast<GLsizeiptr>(raw.size() * sizeof(float)), raw.data());
      g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    }
    return raw;
  }

  std::vector<Float4> state_field(std::size_t which) const {
    const std::vector<float> raw = read_floats(kStates, n * 4 * kBodyStateVec4);
    std::vector<Float4> out(n);
    for (std::size_t i = 0; i < n; ++i) {
      const float* f = raw.data() + i * 4 * kBodyStateVec4 + 4 * which;
      out[i] = {f[0], f[1], f[2], f[3]};
    }
    return out;
  }

  std::vector<sim::Vec3> state_vec(std::size_t which) const {
    const std::vector<Float4> v = state_field(which);
    std::vector<sim::Vec3> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = {v[i].x, v[i].y, v[i].z};
    return out;
  }

  std::vector<std::uint32_t> contact_counts() const {
    std::vector<std::uint32_t> c(3 * n + 1, 0);
    platform->make_current();
    const gl::Functions& g = gl();
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, buffers[kContactCounts]);
    g.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, static_cast<GLsizeiptr>(c.size() * sizeof(std::uint32_t)), c.data());
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    return c;
  }
};

GpuWorld::GpuWorld(Platform& platform, const sph::PhysicsSettings& settings, const std::vector<sph::BodyDesc>& bodies,
                   const GpuWorldOptions& options)
    : impl_(std::make_unique<Impl>()) {
  settings.check();
  Impl& m = *impl_;
  m.platform = &platform;
  m.s = settings;
  m.plan = sph::plan_for(settings.level);
  m.options = options;
  m.n = bodies.size();
  const double half = 0.5 * settings.room_size_m;
  std::vector<Float4> consts(kBodyConstVec4 * m.n), states(kBodyStateVec4 * m.n);
  std::vector<double> bound(m.n);
  double r_dynamic = 0.0;
  for (std::size_t i = 0; i < m.n; ++i) {
    const sph::BodyDesc& b = bodies[i];
    const std::string problems = b.validate();
    if (!problems.empty()) throw std::invalid_argument("gpu physics body " + std::to_string(i) + ": " + problems);
    if (settings.room_walls) {
      for (int a = 0; a < 3; ++a) {
        if (std::fabs(b.position_m[a]) > half) {
          std::ostringstream msg;
          msg << "gpu physics body " << i << ": position_m (" << b.position_m.x << ", " << b.position_m.y << ", "
              << b.position_m.z << ") lies outside the room of edge " << settings.room_size_m;
          throw std::invalid_argument(msg.str());
        }
      }
    }
    bound[i] = b.shape == sph::Shape::kSphere ? b.radius_m : length(b.half_extents_m);
    if (b.mass_kg > 0.0) r_dynamic = std::max(r_dynamic, bound[i]);
  }
  double rmax = 0.0;
  std::vector<GLuint> large_list;
  for (std::size_t i = 0; i < m.n; ++i) {
    const sph::BodyDesc& b = bodies[i];
    const bool stat = b.mass_kg == 0.0;
    const bool box = b.shape == sph::Shape::kBox;
    // Static boxes larger than every dynamic body stay out of the grid (walls, ramps).
    const bool is_large = stat && box && bound[i] > r_dynamic;
    m.large.push_back(is_large ? 1 : 0);
    if (is_large) {
      large_list.push_back(static_cast<GLuint>(i));
    } else {
      rmax = std::max(rmax, bound[i]);
    }
    const sim::Vec3 he = b.half_extents_m;
    sim::Vec3 inertia;
    if (box) {
      inertia = {b.mass_kg * (he.y * he.y + he.z * he.z) / 3.0, b.mass_kg * (he.x * he.x + he.z * he.z) / 3.0,
                 b.mass_kg * (he.x * he.x + he.y * he.y) / 3.0};
    } else {
      const double is = 0.4 * b.mass_kg * b.radius_m * b.radius_m;
      inertia = {is, is, is};
    }
    m.mass.push_back(b.mass_kg);
    m.inertia.push_back(inertia);
    auto f = [](double v) { return static_cast<float>(v); };
    auto inv = [&](double v) { return stat ? 0.0f : f(1.0 / v); };
    consts[kBodyConstVec4 * i] = {f(bound[i]), inv(b.mass_kg), box ? 0.0f : inv(inertia.x), f(b.material.restitution)};
    consts[kBodyConstVec4 * i + 1] = {f(b.material.static_friction), f(b.material.kinetic_friction), box ? 1.0f : 0.0f,
                                      is_large ? 1.0f : 0.0f};
    consts[kBodyConstVec4 * i + 2] = {box ? f(he.x) : 0.0f, box ? f(he.y) : 0.0f, box ? f(he.z) : 0.0f, 0.0f};
    consts[kBodyConstVec4 * i + 3] = {box ? inv(inertia.x) : 0.0f, box ? inv(inertia.y) : 0.0f,
                                      box ? inv(inertia.z) : 0.0f, 0.0f};
    const sim::Vec3 v = stat ? sim::Vec3{} : b.velocity_mps;
    const sim::Vec3 w = stat ? sim::Vec3{} : b.angular_velocity_radps;
    const sim::Quat q = normalized(b.orientation);
    states[kBodyStateVec4 * i] = {f(b.position_m.x), f(b.position_m.y), f(b.position_m.z), 0.0f};
    states[kBodyStateVec4 * i + 1] = {f(v.x), f(v.y), f(v.z), 0.0f};
    states[kBodyStateVec4 * i + 2] = {f(w.x), f(w.y), f(w.z), 0.0f};
    states[kBodyStateVec4 * i + 3] = {0.0f, 0.0f, 0.0f, 0.0f};
    states[kBodyStateVec4 * i + 4] = {f(q.x), f(q.y), f(q.z), f(q.w)};
  }
  m.large_count = large_list.size();
  m.rmax = static_cast<float>(rmax);
  m.cell = static_cast<float>(4.0 * std::max(rmax, 1e-3) + 2.0 * settings.linear_slop_m);
  m.cells = std::max(1, static_cast<int>(std::ceil(settings.room_size_m / m.cell)));
  m.buckets = gpu_grid_buckets(m.n);

  platform.make_current();
  const gl::Functions& g = platform.gl();
  const char* sources[kKernelCount] = {kForces, kScan,      kScatter,  kSortBuckets, kContacts, kPrepare,
                                       kSolve,  kIntegrate, kOffMove,  kOffRules,    kOffCommit};
  const char* names[kKernelCount] = {"physics forces",    "physics scan",      "physics scatter",  "physics sort",
                                     "physics contacts",  "physics prepare",   "physics solve",    "physics integrate",
                                     "physics off move",  "physics off rules", "physics off commit"};
  const bool has_boxes = std::any_of(bodies.begin(), bodies.end(),
                                     [](const sph::BodyDesc& b) { return b.shape == sph::Shape::kBox; });
  const std::string common = common_source(has_boxes);
  try {
    for (int k = 0; k < kKernelCount; ++k) {
      const std::string src = common + sources[k];
      m.programs[k] = build_compute_program(g, src.c_str(), names[k]);
    }
  } catch (...) {
    for (GLuint p : m.programs) {
      if (p != 0) g.DeleteProgram(p);
    }
    throw;
  }
  for (int k = 0; k < kKernelCount; ++k) {
    g.UseProgram(m.programs[k]);
    m.set_uniforms(m.programs[k], 0.0);
    m.h_location[k] = g.GetUniformLocation(m.programs[k], "u_h");
  }
  m.shock_location = g.GetUniformLocation(m.programs[kKSolve], "u_shock");
  m.rest_location = g.GetUniformLocation(m.programs[kKSolve], "u_rest");
  g.UseProgram(0);
  g.GenBuffers(Impl::kBufferCount, m.buffers);
  const std::size_t nb = std::max<std::size_t>(m.n, 1);
  auto alloc = [&](int b, std::size_t bytes, const void* data) {
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, m.buffers[b]);
    g.BufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(bytes), data, GL_DYNAMIC_COPY);
  };
  alloc(Impl::kConsts, nb * kBodyConstVec4 * sizeof(Float4), m.n ? consts.data() : nullptr);
  alloc(Impl::kStates, nb * kBodyStateVec4 * sizeof(Float4), m.n ? states.data() : nullptr);
  alloc(Impl::kCounts, m.buckets * 4, nullptr);
  alloc(Impl::kStarts, (m.buckets + 1) * 4, nullptr);
  alloc(Impl::kFill, m.buckets * 4, nullptr);
  alloc(Impl::kSorted, nb * 4, nullptr);
  alloc(Impl::kCells, nb * 16, nullptr);
  alloc(Impl::kContacts, nb * kGpuMaxContactsPerBody * kContactVec4 * sizeof(Float4), nullptr);
  alloc(Impl::kContactCounts, (3 * nb + 1) * 4, nullptr);
  alloc(Impl::kVelA, nb * 32, nullptr);
  alloc(Impl::kVelB, nb * 32, nullptr);
  large_list.push_back(0);  // never empty
  alloc(Impl::kLarge, large_list.size() * sizeof(GLuint), large_list.data());
  g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
  m.clear_grid();
  if (g.GetError() != GL_NO_ERROR) throw std::runtime_error("gpu physics: cannot allocate storage");
}

GpuWorld::~GpuWorld() {
  Impl& m = *impl_;
  m.platform->make_current();
  const gl::Functions& g = m.gl();
  g.DeleteBuffers(Impl::kBufferCount, m.buffers);
  for (GLuint p : m.programs) g.DeleteProgram(p);
}

void GpuWorld::step(double dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) {
    throw std::invalid_argument("gpu physics step: dt must be finite and positive, got " + std::to_string(dt_s));
  }
  Impl& m = *impl_;
  if (m.n > 0) {
    m.platform->make_current();
    if (m.plan.newtonian) {
      const double h = dt_s / m.plan.substeps;
      for (int k = 0; k < m.plan.substeps; ++k) m.substep(h);
    } else {
      m.off_step(dt_s);
    }
    m.gl().UseProgram(0);
  }
  m.time += dt_s;
  ++m.counters.steps;
}

void GpuWorld::finish() const {
  impl_->platform->make_current();
  impl_->gl().Finish();
}

std::size_t GpuWorld::body_count() const { return impl_->n; }
std::vector<sim::Vec3> GpuWorld::positions() const { return impl_->state_vec(0); }
std::vector<sim::Vec3> GpuWorld::velocities() const { return impl_->state_vec(1); }
std::vector<sim::Vec3> GpuWorld::angular_velocities() const { return impl_->state_vec(2); }
std::vector<sim::Quat> GpuWorld::orientations() const {
  const std::vector<Float4> q = impl_->state_field(4);
  std::vector<sim::Quat> out(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) out[i] = {q[i].w, q[i].x, q[i].y, q[i].z};
  return out;
}

double GpuWorld::kinetic_energy_j() const {
  const Impl& m = *impl_;
  const std::vector<sim::Vec3> v = velocities(), w = angular_velocities();
  const std::vector<sim::Quat> q = orientations();
  double e = 0.0;
  for (std::size_t i = 0; i < m.n; ++i) {
    if (m.mass[i] == 0.0) continue;
    const sim::Vec3 wl = q[i].to_mat3().transpose_times(w[i]);  // body frame
    const sim::Vec3& in = m.inertia[i];
    e += 0.5 * m.mass[i] * dot(v[i], v[i]) + 0.5 * (in.x * wl.x * wl.x + in.y * wl.y * wl.y + in.z * wl.z * wl.z);
  }
  return e;
}

std::size_t GpuWorld::contact_count() const {
  if (impl_->n == 0) return 0;
  const std::vector<std::uint32_t> c = impl_->contact_counts();
  std::size_t sum = 0;
  for (std::size_t i = 0; i < impl_->n; ++i) sum += c[i];
  return sum;
}
std::size_t GpuWorld::overflowed_contacts() const {
  if (impl_->n == 0) return 0;
  return impl_->contact_counts()[impl_->n];
}

std::vector<GpuContact> GpuWorld::contacts() const {
  const Impl& m = *impl_;
  std::vector<GpuContact> out;
  if (m.n == 0 || !m.plan.newtonian) return out;
  const std::vector<std::uint32_t> counts = m.contact_counts();
  const std::size_t per_body = static_cast<std::size_t>(kGpuMaxContactsPerBody) * kContactVec4 * 4;
  const std::vector<float> raw = m.read_floats(Impl::kContacts, m.n * per_body);
  for (std::size_t i = 0; i < m.n; ++i) {
    for (std::uint32_t k = 0; k < counts[i]; ++k) {
      const float* f = raw.data() + i * per_body + k * kContactVec4 * 4;
      std::int32_t ids[4];
      std::memcpy(ids, f + 20, sizeof(ids));
      const auto lo = static_cast<std::size_t>(ids[0]);
      // Each pair once: from the lower body's list, or the only list there is (large bodies).
      if (lo != i && !m.large[lo]) continue;
      GpuContact c;
      c.body_a = static_cast<std::uint32_t>(ids[0]);
      c.body_b = ids[1];
      c.normal = {f[0], f[1], f[2]};
      c.separation_m = f[3];
      c.offset_a_m = {f[4], f[5], f[6]};
      out.push_back(c);
    }
  }
  return out;
}

double GpuWorld::time_s() const { return impl_->time; }
const sph::PhysicsSettings& GpuWorld::settings() const { return impl_->s; }
const GpuWorkCounters& GpuWorld::counters() const { return impl_->counters; }

}  // namespace frameplan::render::physics
