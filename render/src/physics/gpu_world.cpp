#include "frameplan/render/physics/gpu_world.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "../compute_program.h"
#include "../gl_functions.h"
#include "frameplan/render/platform.h"

namespace frameplan::render::physics {
namespace {

namespace sph = sim::physics;

constexpr std::size_t kLocal = 64;
constexpr std::size_t kScanLocal = 1024;

// Shared declarations. Bindings: 0 body constants, 1 body state, 2 bucket counts,
// 3 bucket starts, 4 bucket fill, 5 bodies sorted by bucket, 6 body cells, 7 contacts,
// 8 contact counts (+ overflow counter at [n]), 9 / 10 Jacobi velocities (source /
// destination, two vec4 per body: v, w).
constexpr const char* kCommon = R"glsl(
#version 430 core
#define MAX_CONTACTS 24
struct BodyConst { vec4 a; vec4 b; };  // a: radius, inverse mass, inverse inertia, restitution; b: mu_s, mu_k
struct BodyState { vec4 p; vec4 v; vec4 w; vec4 v0; };  // v0: velocity before forces, w = motion bound
struct Contact {
  vec4 n_sep;  // unit normal from lo towards hi (into the wall), separation
  vec4 lam;    // accumulated normal impulse, tangential impulse (xyz)
  ivec4 ids;   // lo, hi (hi < 0: wall -1 - face)
  vec4 par;    // normal mass, tangent mass, target normal velocity, friction coefficient
};
layout(std430, binding = 0) readonly buffer Consts { BodyConst bc[]; };
layout(std430, binding = 1) buffer States { BodyState bs[]; };
layout(std430, binding = 2) buffer Counts { uint bucket_count[]; };
layout(std430, binding = 3) buffer Starts { uint bucket_start[]; };
layout(std430, binding = 4) buffer Fill { uint bucket_fill[]; };
layout(std430, binding = 5) buffer Sorted { uint sorted_body[]; };
layout(std430, binding = 6) buffer Cells { ivec4 body_cell[]; };
layout(std430, binding = 7) buffer Contacts { Contact contacts[]; };
layout(std430, binding = 8) buffer ContactCounts { uint contact_count[]; };
layout(std430, binding = 9) readonly buffer VelSrc { vec4 vs[]; };
layout(std430, binding = 10) writeonly buffer VelDst { vec4 vd[]; };
uniform uint u_n;
uniform uint u_buckets;   // power of two
uniform float u_h;
uniform vec3 u_gravity;
uniform float u_half;
uniform float u_cell;
uniform int u_cells;      // per axis
uniform float u_rmax;
uniform float u_slop;
uniform uint u_spec;      // speculative contacts
uniform float u_beta;
uniform float u_bounce;
uniform float u_static_speed;
uniform uint u_walls;

ivec3 cell_of(vec3 p) {
  return clamp(ivec3(floor((p + vec3(u_half)) / u_cell)), ivec3(0), ivec3(u_cells - 1));
}
uint bucket_of(ivec3 c) {
  uint h = uint(c.x) * 73856093u ^ uint(c.y) * 19349663u ^ uint(c.z) * 83492791u;
  return h & (u_buckets - 1u);
}
vec3 face_normal(int f) {
  vec3 n = vec3(0.0);
  n[f / 2] = (f % 2 == 0) ? -1.0 : 1.0;
  return n;
}
)glsl";

// Forces, motion bound and grid cell per body; counts bodies per bucket.
constexpr const char* kForces = R"glsl(
layout(local_size_x = 64) in;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  BodyState s = bs[i];
  float inv_m = bc[i].a.y;
  s.v0 = vec4(s.v.xyz, 0.0);
  if (inv_m > 0.0) s.v.xyz += u_gravity * u_h;
  s.v0.w = u_spec != 0u ? length(s.v.xyz) * u_h : 0.0;
  bs[i] = s;
  ivec3 c = cell_of(s.p.xyz);
  uint b = bucket_of(c);
  body_cell[i] = ivec4(c, int(b));
  atomicAdd(bucket_count[b], 1u);
}
)glsl";

// Exclusive prefix sum of the bucket counts, one work group.
constexpr const char* kScan = R"glsl(
layout(local_size_x = 1024) in;
shared uint partial[1024];
void main() {
  uint t = gl_LocalInvocationID.x;
  uint per = (u_buckets + 1023u) / 1024u;
  uint begin = min(t * per, u_buckets), end = min(begin + per, u_buckets);
  uint sum = 0u;
  for (uint k = begin; k < end; ++k) sum += bucket_count[k];
  partial[t] = sum;
  barrier();
  for (uint off = 1u; off < 1024u; off <<= 1) {
    uint add = t >= off ? partial[t - off] : 0u;
    barrier();
    partial[t] += add;
    barrier();
  }
  uint run = partial[t] - sum;  // exclusive
  for (uint k = begin; k < end; ++k) {
    bucket_start[k] = run;
    run += bucket_count[k];
  }
  if (t == 1023u) bucket_start[u_buckets] = partial[t];
}
)glsl";

constexpr const char* kScatter = R"glsl(
layout(local_size_x = 64) in;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  uint b = uint(body_cell[i].w);
  sorted_body[bucket_start[b] + atomicAdd(bucket_fill[b], 1u)] = i;
}
)glsl";

// Each bucket's bodies in index order (insertion sort; buckets hold a few bodies).
constexpr const char* kSortBuckets = R"glsl(
layout(local_size_x = 64) in;
void main() {
  uint b = gl_GlobalInvocationID.x;
  if (b >= u_buckets) return;
  uint begin = bucket_start[b], end = bucket_start[b + 1u];
  for (uint k = begin + 1u; k < end; ++k) {
    uint v = sorted_body[k];
    uint j = k;
    while (j > begin && sorted_body[j - 1u] > v) {
      sorted_body[j] = sorted_body[j - 1u];
      --j;
    }
    sorted_body[j] = v;
  }
}
)glsl";

// Narrow phase: body i's contacts with its neighbours (27 cells, in a fixed order) and the
// room's faces. A pair is stored in both bodies' lists with the same data (lo < hi).
constexpr const char* kContacts = R"glsl(
layout(local_size_x = 64) in;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  vec3 pi = bs[i].p.xyz;
  float ri = bc[i].a.x;
  float mi = min(bs[i].v0.w, u_rmax);
  ivec3 ci = body_cell[i].xyz;
  uint count = 0u, dropped = 0u;
  uint first = i * uint(MAX_CONTACTS);
  for (int dz = -1; dz <= 1; ++dz)
  for (int dy = -1; dy <= 1; ++dy)
  for (int dx = -1; dx <= 1; ++dx) {
    ivec3 c = ci + ivec3(dx, dy, dz);
    if (any(lessThan(c, ivec3(0))) || any(greaterThanEqual(c, ivec3(u_cells)))) continue;
    uint b = bucket_of(c);
    for (uint k = bucket_start[b]; k < bucket_start[b + 1u]; ++k) {
      uint j = sorted_body[k];
      if (j == i || body_cell[j].xyz != c) continue;
      if (bc[i].a.y == 0.0 && bc[j].a.y == 0.0) continue;  // static against static
      uint lo = min(i, j), hi = max(i, j);
      vec3 d = bs[hi].p.xyz - bs[lo].p.xyz;
      float dist = length(d);
      float sep = dist - bc[lo].a.x - bc[hi].a.x;
      float margin = u_slop + min(bs[lo].v0.w, u_rmax) + min(bs[hi].v0.w, u_rmax);
      if (sep >= margin) continue;
      if (count == uint(MAX_CONTACTS)) { ++dropped; continue; }
      vec3 n = dist > 1e-12 ? d / dist : vec3(0.0, 1.0, 0.0);
      contacts[first + count] = Contact(vec4(n, sep), vec4(0.0), ivec4(int(lo), int(hi), 0, 0), vec4(0.0));
      ++count;
    }
  }
  if (u_walls != 0u && bc[i].a.y > 0.0) {
    float wall_margin = u_slop + bs[i].v0.w;
    for (int f = 0; f < 6; ++f) {
      vec3 n = face_normal(f);
      float sep = u_half - ri - dot(pi, n);
      if (sep >= wall_margin) continue;
      if (count == uint(MAX_CONTACTS)) { ++dropped; continue; }
      contacts[first + count] = Contact(vec4(n, sep), vec4(0.0), ivec4(int(i), -1 - f, 0, 0), vec4(0.0));
      ++count;
    }
  }
  contact_count[i] = count;
  if (dropped > 0u) atomicAdd(contact_count[u_n], dropped);
}
)glsl";

// Effective masses (mass splitting), targets, friction; seeds the Jacobi velocities.
constexpr const char* kPrepare = R"glsl(
layout(local_size_x = 64) in;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  uint first = i * uint(MAX_CONTACTS);
  for (uint k = 0u; k < contact_count[i]; ++k) {
    Contact c = contacts[first + k];
    int lo = c.ids.x, hi = c.ids.y;
    vec3 n = c.n_sep.xyz;
    float sep = c.n_sep.w;
    float rl = bc[lo].a.x;
    float wl = bc[lo].a.y * float(contact_count[lo]), il = bc[lo].a.z * float(contact_count[lo]);
    vec3 ra = n * rl;
    vec3 rel = -(bs[lo].v.xyz + cross(bs[lo].w.xyz, ra));
    vec3 pre = -(bs[lo].v0.xyz + cross(bs[lo].w.xyz, ra));
    float wh = 0.0, ih = 0.0, rh = 0.0;
    float mus = bc[lo].b.x, muk = bc[lo].b.y, e = bc[lo].a.w;
    if (hi >= 0) {
      rh = bc[hi].a.x;
      wh = bc[hi].a.y * float(contact_count[hi]);
      ih = bc[hi].a.z * float(contact_count[hi]);
      vec3 rb = -n * rh;
      rel += bs[hi].v.xyz + cross(bs[hi].w.xyz, rb);
      pre += bs[hi].v0.xyz + cross(bs[hi].w.xyz, rb);
      mus = sqrt(mus * bc[hi].b.x);
      muk = sqrt(muk * bc[hi].b.y);
      e = max(e, bc[hi].a.w);
    }
    float kn = wl + wh;
    float kt = kn + rl * rl * il + rh * rh * ih;
    float vn0 = dot(rel, n);
    float pre_vn = dot(pre, n);
    float pre_vt = length(pre - n * pre_vn);
    bool bounce = pre_vn < -u_bounce && vn0 < 0.0;
    float target;
    if (sep > 0.0) {
      target = -sep / u_h;
      if (bounce && vn0 * u_h + sep < 0.0) target = -e * vn0;
    } else {
      target = bounce ? -e * vn0 : 0.0;
      if (sep < -u_slop) target = max(target, u_beta * (-sep - u_slop) / u_h);
    }
    c.par = vec4(kn > 0.0 ? 1.0 / kn : 0.0, kt > 0.0 ? 1.0 / kt : 0.0, target,
                 pre_vt < u_static_speed ? mus : muk);
    contacts[first + k] = c;
  }
  vd[2u * i] = vec4(bs[i].v.xyz, 0.0);
  vd[2u * i + 1u] = vec4(bs[i].w.xyz, 0.0);
}
)glsl";

// One Jacobi sweep: every contact of body i from the previous sweep's velocities.
constexpr const char* kSolve = R"glsl(
layout(local_size_x = 64) in;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  uint first = i * uint(MAX_CONTACTS);
  float inv_m = bc[i].a.y, inv_i = bc[i].a.z;
  vec3 dv = vec3(0.0), dw = vec3(0.0);
  for (uint k = 0u; k < contact_count[i]; ++k) {
    Contact c = contacts[first + k];
    int lo = c.ids.x, hi = c.ids.y;
    vec3 n = c.n_sep.xyz;
    vec3 ra = n * bc[lo].a.x;
    vec3 rel = -(vs[2 * lo].xyz + cross(vs[2 * lo + 1].xyz, ra));
    vec3 rb = vec3(0.0);
    if (hi >= 0) {
      rb = -n * bc[hi].a.x;
      rel += vs[2 * hi].xyz + cross(vs[2 * hi + 1].xyz, rb);
    }
    float vn = dot(rel, n);
    float ln = max(c.lam.x - c.par.x * (vn - c.par.z), 0.0);
    vec3 vt = rel - n * vn;
    vec3 lt = c.lam.yzw - c.par.y * vt;
    float limit = c.par.w * ln;
    float mag = length(lt);
    if (mag > limit) lt *= mag > 0.0 ? limit / mag : 0.0;
    vec3 dp = n * (ln - c.lam.x) + (lt - c.lam.yzw);
    contacts[first + k].lam = vec4(ln, lt);
    if (int(i) == lo) {
      dv -= dp * inv_m;
      dw -= inv_i * cross(ra, dp);
    } else {
      dv += dp * inv_m;
      dw += inv_i * cross(rb, dp);
    }
  }
  vd[2u * i] = vs[2u * i] + vec4(dv, 0.0);
  vd[2u * i + 1u] = vs[2u * i + 1u] + vec4(dw, 0.0);
}
)glsl";

constexpr const char* kIntegrate = R"glsl(
layout(local_size_x = 64) in;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  if (bc[i].a.y == 0.0) return;
  BodyState s = bs[i];
  s.v.xyz = vs[2u * i].xyz;
  s.w.xyz = vs[2u * i + 1u].xyz;
  s.p.xyz += s.v.xyz * u_h;
  bs[i] = s;
}
)glsl";

// Level off, part 1: kinematic move (gravity, position += velocity dt), then the grid.
constexpr const char* kOffMove = R"glsl(
layout(local_size_x = 64) in;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  BodyState s = bs[i];
  if (bc[i].a.y > 0.0) {
    s.v.xyz += u_gravity * u_h;
    s.p.xyz += s.v.xyz * u_h;
  }
  bs[i] = s;
  ivec3 c = cell_of(s.p.xyz);
  uint b = bucket_of(c);
  body_cell[i] = ivec4(c, int(b));
  atomicAdd(bucket_count[b], 1u);
}
)glsl";

// Level off, part 2: the bounding-box rules of settings.h against every overlapping
// neighbour (from the pre-rule state), then the room; the result goes to vd (p, v).
constexpr const char* kOffRules = R"glsl(
layout(local_size_x = 64) in;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  vec3 p = bs[i].p.xyz, v = bs[i].v.xyz;
  if (bc[i].a.y > 0.0) {
    float ri = bc[i].a.x;
    vec3 dp = vec3(0.0), dvel = vec3(0.0);
    ivec3 ci = body_cell[i].xyz;
    uint touching = 0u;
    for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      ivec3 c = ci + ivec3(dx, dy, dz);
      if (any(lessThan(c, ivec3(0))) || any(greaterThanEqual(c, ivec3(u_cells)))) continue;
      uint b = bucket_of(c);
      for (uint k = bucket_start[b]; k < bucket_start[b + 1u]; ++k) {
        uint j = sorted_body[k];
        if (j == i || body_cell[j].xyz != c) continue;
        vec3 pj = bs[j].p.xyz;
        float rj = bc[j].a.x;
        vec3 ov = min(p + ri, pj + rj) - max(p - ri, pj - rj);
        if (any(lessThanEqual(ov, vec3(0.0)))) continue;
        int axis = ov.x <= ov.y && ov.x <= ov.z ? 0 : (ov.y <= ov.z ? 1 : 2);
        float dir = pj[axis] >= p[axis] ? 1.0 : -1.0;  // from i towards j
        float e = max(bc[i].a.w, bc[j].a.w);
        ++touching;
        if (bc[j].a.y > 0.0) {
          dp[axis] -= dir * 0.5 * ov[axis];
          float vj = bs[j].v[axis];
          if ((v[axis] - vj) * dir > 0.0) {
            float u = 0.5 * (v[axis] + vj);
            dvel[axis] += (u - e * (v[axis] - u)) - v[axis];
          }
        } else {
          dp[axis] -= dir * ov[axis];
          if (v[axis] * dir > 0.0) dvel[axis] += -e * v[axis] - v[axis];
        }
      }
    }
    p += dp;
    v += dvel;
    if (u_walls != 0u) {
      float e = bc[i].a.w;
      for (int a = 0; a < 3; ++a) {
        if (p[a] - ri < -u_half) {
          p[a] += -u_half - (p[a] - ri);
          if (v[a] < 0.0) v[a] = -e * v[a];
          ++touching;
        } else if (p[a] + ri > u_half) {
          p[a] -= p[a] + ri - u_half;
          if (v[a] > 0.0) v[a] = -e * v[a];
          ++touching;
        }
      }
    }
    contact_count[i] = touching;
  } else {
    contact_count[i] = 0u;
  }
  vd[2u * i] = vec4(p, 0.0);
  vd[2u * i + 1u] = vec4(v, 0.0);
}
)glsl";

constexpr const char* kOffCommit = R"glsl(
layout(local_size_x = 64) in;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  bs[i].p.xyz = vs[2u * i].xyz;
  bs[i].v.xyz = vs[2u * i + 1u].xyz;
}
)glsl";

enum Kernel { kKForces, kKScan, kKScatter, kKSort, kKContacts, kKPrepare, kKSolve, kKIntegrate, kKOffMove, kKOffRules,
              kKOffCommit, kKernelCount };

struct Float4 {
  float x, y, z, w;
};

std::size_t next_pow2(std::size_t v) {
  std::size_t p = 1;
  while (p < v) p <<= 1;
  return p;
}

}  // namespace

struct GpuWorld::Impl {
  Platform* platform = nullptr;
  sph::PhysicsSettings s;
  sph::LevelPlan plan;
  std::size_t n = 0;
  std::size_t buckets = 1024;
  int cells = 1;
  float cell = 1.0f, rmax = 0.0f;
  double time = 0.0;
  GpuWorkCounters counters;
  std::vector<double> mass, inertia;
  GLuint programs[kKernelCount] = {};
  // Buffers at the bindings of kCommon.
  enum { kConsts, kStates, kCounts, kStarts, kFill, kSorted, kCells, kContacts, kContactCounts, kVelA, kVelB,
         kBufferCount };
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
    u1ui("u_n", static_cast<GLuint>(n));
    u1ui("u_buckets", static_cast<GLuint>(buckets));
    u1f("u_h", h);
    const GLint gl_g = g.GetUniformLocation(program, "u_gravity");
    if (gl_g >= 0) {
      g.Uniform3f(gl_g, static_cast<float>(s.gravity_mps2.x), static_cast<float>(s.gravity_mps2.y),
                  static_cast<float>(s.gravity_mps2.z));
    }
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
  }

  // Uniform values live in the program objects: all are set once (set_uniforms), the
  // sub-step length only when it changes.
  GLint h_location[kKernelCount] = {};
  double last_h[kKernelCount] = {};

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

  void bind_velocities(bool a_is_source) const {
    const gl::Functions& g = gl();
    g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 9, buffers[a_is_source ? kVelA : kVelB]);
    g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 10, buffers[a_is_source ? kVelB : kVelA]);
  }

  void bind_all() const {
    const gl::Functions& g = gl();
    for (int b = 0; b < kVelA; ++b) g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, static_cast<GLuint>(b), buffers[b]);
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
    bool a_source = true;
    for (int it = 0; it < plan.velocity_iterations; ++it) {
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

  std::vector<Float4> read(int buffer, std::size_t count, std::size_t stride_floats, std::size_t offset) const {
    std::vector<float> raw(count * stride_floats);
    if (count > 0) {
      platform->make_current();
      const gl::Functions& g = gl();
      g.BindBuffer(GL_SHADER_STORAGE_BUFFER, buffers[buffer]);
      g.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, static_cast<GLsizeiptr>(raw.size() * sizeof(float)), raw.data());
      g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    }
    std::vector<Float4> out(count);
    for (std::size_t i = 0; i < count; ++i) {
      const float* f = raw.data() + i * stride_floats + offset;
      out[i] = {f[0], f[1], f[2], f[3]};
    }
    return out;
  }

  std::vector<sim::Vec3> state_vec(std::size_t which) const {
    const std::vector<Float4> v = read(kStates, n, 16, 4 * which);
    std::vector<sim::Vec3> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = {v[i].x, v[i].y, v[i].z};
    return out;
  }

  std::vector<std::uint32_t> contact_counts() const {
    std::vector<std::uint32_t> c(n + 1, 0);
    platform->make_current();
    const gl::Functions& g = gl();
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, buffers[kContactCounts]);
    g.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, static_cast<GLsizeiptr>(c.size() * sizeof(std::uint32_t)), c.data());
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    return c;
  }
};

GpuWorld::GpuWorld(Platform& platform, const sph::PhysicsSettings& settings, const std::vector<sph::BodyDesc>& bodies)
    : impl_(std::make_unique<Impl>()) {
  settings.check();
  Impl& m = *impl_;
  m.platform = &platform;
  m.s = settings;
  m.plan = sph::plan_for(settings.level);
  m.n = bodies.size();
  const double half = 0.5 * settings.room_size_m;
  std::vector<Float4> consts(2 * m.n), states(4 * m.n);
  double rmax = 0.0;
  for (std::size_t i = 0; i < m.n; ++i) {
    const sph::BodyDesc& b = bodies[i];
    const std::string problems = b.validate();
    if (!problems.empty()) throw std::invalid_argument("gpu physics body " + std::to_string(i) + ": " + problems);
    if (b.shape != sph::Shape::kSphere) {
      throw std::invalid_argument("gpu physics body " + std::to_string(i) +
                                  ": the GPU path supports spheres only (boxes run on the CPU World)");
    }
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
    const bool stat = b.mass_kg == 0.0;
    const double inertia = 0.4 * b.mass_kg * b.radius_m * b.radius_m;
    m.mass.push_back(b.mass_kg);
    m.inertia.push_back(inertia);
    rmax = std::max(rmax, b.radius_m);
    consts[2 * i] = {static_cast<float>(b.radius_m), stat ? 0.0f : static_cast<float>(1.0 / b.mass_kg),
                     stat ? 0.0f : static_cast<float>(1.0 / inertia), static_cast<float>(b.material.restitution)};
    consts[2 * i + 1] = {static_cast<float>(b.material.static_friction), static_cast<float>(b.material.kinetic_friction),
                         0.0f, 0.0f};
    const sim::Vec3 v = stat ? sim::Vec3{} : b.velocity_mps;
    const sim::Vec3 w = stat ? sim::Vec3{} : b.angular_velocity_radps;
    states[4 * i] = {static_cast<float>(b.position_m.x), static_cast<float>(b.position_m.y),
                     static_cast<float>(b.position_m.z), 0.0f};
    states[4 * i + 1] = {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z), 0.0f};
    states[4 * i + 2] = {static_cast<float>(w.x), static_cast<float>(w.y), static_cast<float>(w.z), 0.0f};
    states[4 * i + 3] = {0.0f, 0.0f, 0.0f, 0.0f};
  }
  m.rmax = static_cast<float>(rmax);
  m.cell = static_cast<float>(4.0 * std::max(rmax, 1e-3) + 2.0 * settings.linear_slop_m);
  m.cells = std::max(1, static_cast<int>(std::ceil(settings.room_size_m / m.cell)));
  m.buckets = next_pow2(std::max<std::size_t>(1024, 2 * m.n));

  platform.make_current();
  const gl::Functions& g = platform.gl();
  const char* sources[kKernelCount] = {kForces, kScan,      kScatter,  kSortBuckets, kContacts, kPrepare,
                                       kSolve,  kIntegrate, kOffMove,  kOffRules,    kOffCommit};
  const char* names[kKernelCount] = {"physics forces",    "physics scan",      "physics scatter",  "physics sort",
                                     "physics contacts",  "physics prepare",   "physics solve",    "physics integrate",
                                     "physics off move",  "physics off rules", "physics off commit"};
  try {
    for (int k = 0; k < kKernelCount; ++k) {
      const std::string src = std::string(kCommon) + sources[k];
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
  g.UseProgram(0);
  g.GenBuffers(Impl::kBufferCount, m.buffers);
  const std::size_t nb = std::max<std::size_t>(m.n, 1);
  auto alloc = [&](int b, std::size_t bytes, const void* data) {
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, m.buffers[b]);
    g.BufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(bytes), data, GL_DYNAMIC_COPY);
  };
  alloc(Impl::kConsts, std::max<std::size_t>(consts.size(), 2) * sizeof(Float4), m.n ? consts.data() : nullptr);
  alloc(Impl::kStates, std::max<std::size_t>(states.size(), 4) * sizeof(Float4), m.n ? states.data() : nullptr);
  alloc(Impl::kCounts, m.buckets * 4, nullptr);
  alloc(Impl::kStarts, (m.buckets + 1) * 4, nullptr);
  alloc(Impl::kFill, m.buckets * 4, nullptr);
  alloc(Impl::kSorted, nb * 4, nullptr);
  alloc(Impl::kCells, nb * 16, nullptr);
  alloc(Impl::kContacts, nb * kGpuMaxContactsPerBody * 64, nullptr);
  alloc(Impl::kContactCounts, (nb + 1) * 4, nullptr);
  alloc(Impl::kVelA, nb * 32, nullptr);
  alloc(Impl::kVelB, nb * 32, nullptr);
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

double GpuWorld::kinetic_energy_j() const {
  const Impl& m = *impl_;
  const std::vector<sim::Vec3> v = velocities(), w = angular_velocities();
  double e = 0.0;
  for (std::size_t i = 0; i < m.n; ++i) {
    if (m.mass[i] == 0.0) continue;
    e += 0.5 * m.mass[i] * dot(v[i], v[i]) + 0.5 * m.inertia[i] * dot(w[i], w[i]);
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
double GpuWorld::time_s() const { return impl_->time; }
const sph::PhysicsSettings& GpuWorld::settings() const { return impl_->s; }
const GpuWorkCounters& GpuWorld::counters() const { return impl_->counters; }

}  // namespace frameplan::render::physics
