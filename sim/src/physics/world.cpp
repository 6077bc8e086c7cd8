#include "frameplan/sim/physics/world.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "frameplan/sim/physics/broad_phase.h"
#include "frameplan/sim/physics/collision.h"
#include "../threads.h"

namespace frameplan::sim::physics {
namespace {

constexpr std::uint32_t kNoBody = 0xFFFFFFFFu;
constexpr std::uint32_t kMaxBodies = (1u << 24) - 8;  // body ids share 24 bits of a contact key
constexpr double kShockNormal = 0.7;  // |n . up| above which a contact is "support"

// Threads per phase. A phase is split over threads only when each thread gets at least this
// much work: serial work many times what a fork/join costs on idle cores, which is far more
// when other processes share the cores (a late thread holds up the join). Each constant is
// that amount of work in its phase's unit (bodies, pairs, contacts x sweeps), from the
// phases' serial costs per item measured on the 10000-sphere scene
// (data/perf/6aec72d885c7b916/README.md).
constexpr std::size_t kMinBodiesPerThread = 2500;
constexpr std::size_t kMinPairsPerThread = 400;
constexpr std::size_t kMinContactSweepsPerThread = 3000;  // contacts x sweeps
// Work is handed out in fixed chunks (dynamic schedule): outputs are per chunk and joined in
// chunk order, so results do not depend on the thread count, and a thread that the scheduler
// delays holds up only the chunk it has taken, not a fixed share of the phase (the join still
// waits for it: the thread tuner below covers that).
constexpr std::int64_t kBodiesPerChunk = 1024;
constexpr std::int64_t kPairsPerChunk = 256;
constexpr std::uint32_t kContactsPerChunk = 64;
// Thread tuner (world.h): in every window of kTuneWindow steps that have parallel work, the
// last kTuneProbeSteps run in the mode not chosen (one thread or all); the tuner switches when
// they took less than kTuneSwitch of the two steps before them.
constexpr std::uint64_t kTuneWindow = 32;
constexpr std::uint64_t kTuneProbeSteps = 2;
constexpr double kTuneSwitch = 0.9;

// Symmetric 3x3: xx, yy, zz, xy, xz, yz.
using Sym3 = std::array<double, 6>;
Vec3 mul(const Sym3& m, const Vec3& v) {
  return {m[0] * v.x + m[3] * v.y + m[4] * v.z, m[3] * v.x + m[1] * v.y + m[5] * v.z,
          m[4] * v.x + m[5] * v.y + m[2] * v.z};
}

struct SolverBody {
  Vec3 v, w, pv, pw;
  double inv_mass = 0.0;
  Sym3 inv_inertia{};
};

struct SolverContact {
  std::uint32_t a = 0, b = kNoBody;  // b == kNoBody: the room or a static body
  std::uint8_t lower = 0;           // shock sweep: 1 = a is the lower body, 2 = b is
  bool far = false;
  std::uint64_t key = 0;
  Vec3 n, t1, t2, ra, rb;
  double mass_n = 0, mass_t1 = 0, mass_t2 = 0;           // both bodies
  double shock_n = 0, shock_t1 = 0, shock_t2 = 0;        // upper body only
  double mu = 0, target_vn = 0, target_pseudo = 0, separation = 0, height = 0, restitution = 0;
  bool bounce_armed = false;  // gets a restitution impulse after the iterations
  bool pull = false;          // pseudo-impulse may be negative (time-of-impact correction)
  double ln = 0, lt1 = 0, lt2 = 0, lp = 0;  // accumulated impulses: both bodies
  double sn = 0, st1 = 0, st2 = 0;          // accumulated shock-sweep impulses: upper body only
};

// Threads for `work` items when each thread should get at least `per_thread` of them.
int threads_for(int max_threads, std::size_t work, std::size_t per_thread) {
  return static_cast<int>(std::clamp<std::size_t>(work / per_thread, 1, static_cast<std::size_t>(max_threads)));
}

template <typename T>
struct alignas(64) ChunkOut {  // one cache line apart: threads never share a vector's header
  std::vector<T> items;
};

Vec3 any_perpendicular(const Vec3& n) {
  const Vec3 t = std::fabs(n.x) < 0.57 ? cross(n, Vec3{1, 0, 0}) : cross(n, Vec3{0, 1, 0});
  return normalized(t);
}

std::uint64_t contact_key(std::uint32_t a, std::uint32_t b_or_wall, std::uint16_t feature) {
  return (static_cast<std::uint64_t>(a) << 40) | (static_cast<std::uint64_t>(b_or_wall) << 16) | feature;
}

}  // namespace

struct World::Impl {
  PhysicsSettings s;
  LevelPlan plan;
  double half = 50.0;
  double time = 0.0;
  WorkCounters counters;
  double max_pen = 0.0;

  // Bodies, structure of arrays.
  std::vector<std::uint8_t> shape, is_static;
  std::vector<double> radius, hx, hy, hz, bound_radius, mass, inv_mass, dyn, inv_ix, inv_iy, inv_iz;
  std::vector<double> px, py, pz, qw, qx, qy, qz, vx, vy, vz, wx, wy, wz, fx, fy, fz, tx, ty, tz;
  std::vector<double> v0x, v0y, v0z, w0x, w0y, w0z;  // velocities before this sub-step's forces
  std::vector<double> mu_s, mu_k, rest;

  // Per sub-step scratch.
  std::vector<double> min_x, min_y, min_z, max_x, max_y, max_z, motion;
  std::vector<Mat3> rot;
  std::vector<Sym3> inv_i_world;
  UniformGrid grid;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  std::vector<ChunkOut<SolverContact>> chunk_contacts;  // narrow phase: pair chunks, then wall chunks
  std::vector<SolverContact> contacts;
  std::size_t last_contact_count = 0;
  std::vector<SolverBody> sb;
  std::vector<std::uint32_t> parent, island_start, island_order, contact_order, contact_island, chunk_start;

  // Warm start: open-addressing table of the previous sub-step's contacts.
  std::vector<std::uint64_t> ws_keys;  // key + 1; 0 = empty
  std::vector<std::uint32_t> ws_index;
  std::vector<SolverContact> ws_contacts;

  // Threads. want_threads: settings.threads resolved; step_threads: the thread tuner's cap for
  // this step (World::step), 1 or want_threads.
  int want_threads = 1, step_threads = 1;
  bool tuner_serial = false;          // the tuner has chosen one thread
  std::uint64_t tuner_steps = 0;      // steps with parallel work so far
  double tuner_chosen[2] = {0, 0};    // wall time of the last two steps in the chosen mode
  double tuner_probe = 0;             // wall time of the probe steps (the other mode)

  // Threads for a phase of `work` items, each thread wanting at least `per_thread` of them
  // (and at most `units` threads: the phase's chunks); counts the phase when it has work for
  // more than one thread, whether or not the tuner lets it run so.
  int phase_threads(std::size_t work, std::size_t per_thread, std::size_t units = SIZE_MAX) {
    const int t = std::min<int>(threads_for(want_threads, work, per_thread),
                                static_cast<int>(std::min<std::size_t>(units, 1u << 30)));
    if (t <= 1) return 1;
    ++counters.parallel_regions;
    return std::min(t, step_threads);
  }

  std::size_t size() const { return px.size(); }
  ShapeInstance instance(std::uint32_t i) const {
    return {static_cast<Shape>(shape[i]), {px[i], py[i], pz[i]}, rot[i], radius[i], {hx[i], hy[i], hz[i]}};
  }
  Vec3 pos(std::uint32_t i) const { return {px[i], py[i], pz[i]}; }
  Vec3 vel(std::uint32_t i) const { return {vx[i], vy[i], vz[i]}; }
  Vec3 ang(std::uint32_t i) const { return {wx[i], wy[i], wz[i]}; }

  std::uint32_t find(std::uint32_t i) {
    while (parent[i] != i) {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  }

  const SolverContact* warm(std::uint64_t key) const {
    if (ws_keys.empty()) return nullptr;
    const std::size_t mask = ws_keys.size() - 1;
    std::size_t slot = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 20) & mask;
    while (ws_keys[slot] != 0) {
      if (ws_keys[slot] == key + 1) return &ws_contacts[ws_index[slot]];
      slot = (slot + 1) & mask;
    }
    return nullptr;
  }

  void store_warm_start() {
    ws_contacts.swap(contacts);
    std::size_t cap = 16;
    while (cap < 2 * ws_contacts.size()) cap <<= 1;
    ws_keys.assign(cap, 0);
    ws_index.assign(cap, 0);
    const std::size_t mask = cap - 1;
    for (std::uint32_t k = 0; k < ws_contacts.size(); ++k) {
      const std::uint64_t key = ws_contacts[k].key;
      std::size_t slot = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 20) & mask;
      while (ws_keys[slot] != 0 && ws_keys[slot] != key + 1) slot = (slot + 1) & mask;
      ws_keys[slot] = key + 1;
      ws_index[slot] = k;
    }
  }

  // Bounds, rotation matrices, world inverse inertia, torques. With `newton`, also the
  // forces (after keeping the velocities before them) and the solver's body array.
  void prepare_bodies(double h, int nt, bool newton);
  void make_contact(std::uint32_t a, std::uint32_t b, std::uint32_t b_key, const Vec3& n,
                    const ContactPoint& cp, bool single_point, double h, std::vector<SolverContact>* out) const;
  void collide_all(double h);
  void build_islands();
  void solve_island(std::uint32_t island, std::uint64_t* solves);
  void integrate(double h, int nt);
  void tune(double wall_s, bool probe, std::uint64_t window_pos);
  void substep(double h);
  void off_step(double dt);
};

void World::Impl::prepare_bodies(double h, int nt, bool newton) {
  const auto n = static_cast<std::int64_t>(size());
  const double slop = s.linear_slop_m;
  const bool spec = plan.speculative_contacts;
  const Vec3 g = s.gravity_mps2;
  if (newton) sb.resize(size());
#pragma omp parallel for schedule(dynamic, kBodiesPerChunk) num_threads(nt) if (nt > 1)
  for (std::int64_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (newton) {
      v0x[i] = vx[i]; v0y[i] = vy[i]; v0z[i] = vz[i];
      w0x[i] = wx[i]; w0y[i] = wy[i]; w0z[i] = wz[i];
      vx[i] += (g.x * dyn[i] + fx[i] * inv_mass[i]) * h;
      vy[i] += (g.y * dyn[i] + fy[i] * inv_mass[i]) * h;
      vz[i] += (g.z * dyn[i] + fz[i] * inv_mass[i]) * h;
    }
    const Mat3 r = Quat{qw[i], qx[i], qy[i], qz[i]}.to_mat3();
    rot[i] = r;
    if (dyn[i] > 0.0) {
      const double d[3] = {inv_ix[i], inv_iy[i], inv_iz[i]};
      Sym3& m = inv_i_world[i];
      auto e = [&](int a, int b) {
        return r.m[a][0] * d[0] * r.m[b][0] + r.m[a][1] * d[1] * r.m[b][1] + r.m[a][2] * d[2] * r.m[b][2];
      };
      m = {e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2)};
      if (tx[i] != 0.0 || ty[i] != 0.0 || tz[i] != 0.0) {
        const Vec3 dw = mul(m, Vec3{tx[i], ty[i], tz[i]}) * h;
        wx[i] += dw.x; wy[i] += dw.y; wz[i] += dw.z;
      }
    } else {
      inv_i_world[i] = Sym3{};
    }
    Vec3 ext;
    if (shape[i] == static_cast<std::uint8_t>(Shape::kSphere)) {
      ext = {radius[i], radius[i], radius[i]};
    } else {
      for (int a = 0; a < 3; ++a) {
        ext[a] = std::fabs(r.m[a][0]) * hx[i] + std::fabs(r.m[a][1]) * hy[i] + std::fabs(r.m[a][2]) * hz[i];
      }
    }
    double grow = 0.5 * slop;
    Vec3 lo{}, hi{};
    if (spec) {
      const double rot_motion = length(ang(static_cast<std::uint32_t>(i))) * bound_radius[i] * h;
      grow += rot_motion;
      lo = {std::min(vx[i], 0.0) * h, std::min(vy[i], 0.0) * h, std::min(vz[i], 0.0) * h};
      hi = {std::max(vx[i], 0.0) * h, std::max(vy[i], 0.0) * h, std::max(vz[i], 0.0) * h};
      motion[i] = length(vel(static_cast<std::uint32_t>(i))) * h + rot_motion;
    } else {
      motion[i] = 0.0;
    }
    min_x[i] = px[i] - ext.x - grow + lo.x;
    min_y[i] = py[i] - ext.y - grow + lo.y;
    min_z[i] = pz[i] - ext.z - grow + lo.z;
    max_x[i] = px[i] + ext.x + grow + hi.x;
    max_y[i] = py[i] + ext.y + grow + hi.y;
    max_z[i] = pz[i] + ext.z + grow + hi.z;
    if (newton) {
      SolverBody& b = sb[i];
      b.inv_mass = inv_mass[i];
      b.inv_inertia = inv_i_world[i];
      b.v = vel(static_cast<std::uint32_t>(i));
      b.w = ang(static_cast<std::uint32_t>(i));
      b.pv = Vec3{};
      b.pw = Vec3{};
    }
  }
}

void World::Impl::make_contact(std::uint32_t a, std::uint32_t b, std::uint32_t b_key, const Vec3& n,
                               const ContactPoint& cp, bool single_point, double h,
                               std::vector<SolverContact>* out) const {
  SolverContact c;
  c.a = a;
  c.b = (b != kNoBody && dyn[b] > 0.0) ? b : kNoBody;
  c.key = contact_key(a, b_key, cp.feature);
  c.n = n;
  c.separation = cp.separation_m;
  c.ra = cp.point_m - pos(a);
  const Vec3 va = vel(a) + cross(ang(a), c.ra);
  Vec3 vb{};
  if (c.b != kNoBody) {
    c.rb = cp.point_m - pos(c.b);
    vb = vel(c.b) + cross(ang(c.b), c.rb);
  }
  const Vec3 vrel = vb - va;
  const double vn0 = dot(vrel, n);  // after this sub-step's forces: the impact speed
  const Vec3 vt = vrel - n * vn0;
  const double vt_len = length(vt);
  // Before the forces: decides whether a contact bounces and whether it sticks, so that
  // gravity's pull during one sub-step neither bounces nor unsticks a resting body.
  Vec3 pre_rel = -(Vec3{v0x[a], v0y[a], v0z[a]} + cross(Vec3{w0x[a], w0y[a], w0z[a]}, c.ra));
  if (c.b != kNoBody) {
    pre_rel += Vec3{v0x[c.b], v0y[c.b], v0z[c.b]} + cross(Vec3{w0x[c.b], w0y[c.b], w0z[c.b]}, c.rb);
  }
  const double pre_vn = dot(pre_rel, n);
  const double pre_vt = length(pre_rel - n * pre_vn);
  c.t1 = vt_len > 1e-9 ? vt * (1.0 / vt_len) : any_perpendicular(n);
  c.t2 = cross(n, c.t1);

  auto part = [&](std::uint32_t body, const Vec3& r, const Vec3& dir) {
    const Vec3 rn = cross(r, dir);
    return inv_mass[body] + dot(rn, mul(inv_i_world[body], rn));
  };
  const Vec3 dirs[3] = {c.n, c.t1, c.t2};
  double both[3], upper_only[3];
  const bool has_b = c.b != kNoBody;
  // Shock sweep: the lower body (along -gravity) is treated as immovable.
  const double g_len = length(s.gravity_mps2);
  if (has_b && g_len > 0.0) {
    const Vec3 up = s.gravity_mps2 * (-1.0 / g_len);
    if (std::fabs(dot(n, up)) > kShockNormal) c.lower = dot(pos(a), up) < dot(pos(c.b), up) ? 1 : 2;
    c.height = dot(cp.point_m, up);
  } else if (g_len > 0.0) {
    c.height = dot(cp.point_m, s.gravity_mps2 * (-1.0 / g_len));
  }
  for (int k = 0; k < 3; ++k) {
    const double ka = part(a, c.ra, dirs[k]);
    const double kb = has_b ? part(c.b, c.rb, dirs[k]) : 0.0;
    both[k] = ka + kb > 0.0 ? 1.0 / (ka + kb) : 0.0;
    const double ku = c.lower == 1 ? kb : (c.lower == 2 ? ka : ka + kb);
    upper_only[k] = ku > 0.0 ? 1.0 / ku : 0.0;
  }
  c.mass_n = both[0]; c.mass_t1 = both[1]; c.mass_t2 = both[2];
  c.shock_n = upper_only[0]; c.shock_t1 = upper_only[1]; c.shock_t2 = upper_only[2];

  const double mus = b != kNoBody ? std::sqrt(mu_s[a] * mu_s[b]) : mu_s[a];
  const double muk = b != kNoBody ? std::sqrt(mu_k[a] * mu_k[b]) : mu_k[a];
  const double e = b != kNoBody ? std::max(rest[a], rest[b]) : rest[a];
  c.mu = pre_vt < s.static_friction_speed_mps ? mus : muk;
  const double sep = cp.separation_m;
  const bool bounce = pre_vn < -s.bounce_threshold_mps && vn0 < 0.0;
  c.restitution = e;
  // Restitution by Poisson's hypothesis: the iterations solve the compression phase (the
  // contact stops closing), then the restitution phase adds e times the compression impulse.
  // For e = 1 this keeps kinetic energy even when several contacts collide at once.
  if (sep > 0.0) {
    c.target_vn = -sep / h;
    if (bounce && vn0 * h + sep < 0.0) {  // it hits within this sub-step: bounce now
      c.target_vn = 0.0;
      c.bounce_armed = e > 0.0;
      // The new velocity holds for the whole sub-step, but the body should first close the
      // gap and only then move away: a pseudo-velocity towards the contact of (1 + e) sep / h
      // puts it where the exact time-of-impact bounce would (positions only, no energy).
      // Single-point contacts only: the pulls of a multi-point manifold can disagree (a tilted
      // face) and then fight each other; a face manifold bounces up to one sub-step early.
      if (single_point) {
        c.target_pseudo = -(1.0 + e) * sep / h;
        c.pull = true;
      }
    }
  } else {
    c.target_vn = 0.0;
    c.bounce_armed = bounce && e > 0.0;
  }
  if (!c.pull) {
    c.target_pseudo = sep < -s.linear_slop_m ? s.position_correction * (-sep - s.linear_slop_m) / h : 0.0;
  }
  if (s.lod_distance_m > 0.0) {
    const double d2 = s.lod_distance_m * s.lod_distance_m;
    const Vec3 da = pos(a) - s.viewer;
    bool far = dot(da, da) > d2;
    if (b != kNoBody) {
      const Vec3 db = pos(b) - s.viewer;
      far = far && dot(db, db) > d2;
    }
    c.far = far;
  }
  if (const SolverContact* old = warm(c.key)) {
    c.ln = old->ln;
    const Vec3 f = old->t1 * old->lt1 + old->t2 * old->lt2;
    c.lt1 = dot(f, c.t1);
    c.lt2 = dot(f, c.t2);
    if (c.lower != 0 && old->lower == c.lower) {
      c.sn = old->sn;
      const Vec3 fs = old->t1 * old->st1 + old->t2 * old->st2;
      c.st1 = dot(fs, c.t1);
      c.st2 = dot(fs, c.t2);
    }
  }
  out->push_back(c);
}

void World::Impl::collide_all(double h) {
  const AabbSoa boxes{min_x.data(), min_y.data(), min_z.data(), max_x.data(), max_y.data(),
                      max_z.data(), is_static.data(), size()};
  const int broad_threads = phase_threads(size(), kMinBodiesPerThread);
  grid.find_pairs(boxes, broad_threads, &pairs);
  counters.broad_tests += grid.tests();
  // Pair chunks, then chunks of bodies against the room's faces: the same order as one loop
  // over the pairs followed by one over the bodies.
  const auto n_pairs = static_cast<std::int64_t>(pairs.size());
  const auto n_bodies = static_cast<std::int64_t>(size());
  const std::int64_t pair_chunks = (n_pairs + kPairsPerChunk - 1) / kPairsPerChunk;
  const std::int64_t wall_chunks = s.room_walls ? (n_bodies + kBodiesPerChunk - 1) / kBodiesPerChunk : 0;
  const std::int64_t chunks = pair_chunks + wall_chunks;
  chunk_contacts.resize(static_cast<std::size_t>(chunks));
  // The wall test of a body is a few comparisons unless it is near a face: count a quarter.
  const int nt = phase_threads(pairs.size() + size() / 4, kMinPairsPerThread);
  const double slop = s.linear_slop_m;
  std::uint64_t narrow = 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt) reduction(+ : narrow) if (nt > 1)
  for (std::int64_t ch = 0; ch < chunks; ++ch) {
    std::vector<SolverContact>& out = chunk_contacts[static_cast<std::size_t>(ch)].items;
    out.clear();
    Manifold m;
    if (ch < pair_chunks) {
      const std::int64_t k_end = std::min(n_pairs, (ch + 1) * kPairsPerChunk);
      for (std::int64_t k = ch * kPairsPerChunk; k < k_end; ++k) {
        auto [i, j] = pairs[static_cast<std::size_t>(k)];
        if (dyn[i] == 0.0) std::swap(i, j);  // the dynamic body first
        ++narrow;
        const double margin = slop + motion[i] + motion[j];
        if (!collide(instance(i), instance(j), margin, &m)) continue;
        for (int p = 0; p < m.count; ++p) make_contact(i, j, j, m.normal, m.points[p], m.count == 1, h, &out);
      }
      continue;
    }
    const std::int64_t b0 = (ch - pair_chunks) * kBodiesPerChunk;
    const std::int64_t b_end = std::min(n_bodies, b0 + kBodiesPerChunk);
    for (std::int64_t k = b0; k < b_end; ++k) {
      const auto i = static_cast<std::uint32_t>(k);
      if (dyn[i] == 0.0) continue;
      const double margin = slop + motion[i];
      const double lo[3] = {min_x[i], min_y[i], min_z[i]}, hi[3] = {max_x[i], max_y[i], max_z[i]};
      for (int w = 0; w < 6; ++w) {
        const int axis = w / 2;
        const bool near = (w % 2 == 0) ? lo[axis] <= -half + margin : hi[axis] >= half - margin;
        if (!near) continue;
        ++narrow;
        if (!collide_wall(instance(i), w, half, margin, &m)) continue;
        for (int p = 0; p < m.count; ++p) {
          make_contact(i, kNoBody, kMaxBodies + static_cast<std::uint32_t>(w), m.normal, m.points[p], m.count == 1, h,
                       &out);
        }
      }
    }
  }
  counters.narrow_tests += narrow;
  contacts.clear();
  for (const auto& c : chunk_contacts) contacts.insert(contacts.end(), c.items.begin(), c.items.end());
}

void World::Impl::solve_island(std::uint32_t island, std::uint64_t* solves) {
  const std::uint32_t begin = island_start[island], end = island_start[island + 1];
  auto apply = [&](const SolverContact& c, const Vec3& p, bool a_fixed, bool b_fixed, bool pseudo) {
    SolverBody& ba = sb[c.a];
    if (!a_fixed) {
      (pseudo ? ba.pv : ba.v) -= p * ba.inv_mass;
      (pseudo ? ba.pw : ba.w) -= mul(ba.inv_inertia, cross(c.ra, p));
    }
    if (c.b != kNoBody && !b_fixed) {
      SolverBody& bb = sb[c.b];
      (pseudo ? bb.pv : bb.v) += p * bb.inv_mass;
      (pseudo ? bb.pw : bb.w) += mul(bb.inv_inertia, cross(c.rb, p));
    }
  };
  auto rel = [&](const SolverContact& c, bool pseudo) {
    const SolverBody& ba = sb[c.a];
    Vec3 v = -((pseudo ? ba.pv : ba.v) + cross(pseudo ? ba.pw : ba.w, c.ra));
    if (c.b != kNoBody) {
      const SolverBody& bb = sb[c.b];
      v += (pseudo ? bb.pv : bb.v) + cross(pseudo ? bb.pw : bb.w, c.rb);
    }
    return v;
  };
  const int iters = plan.velocity_iterations;
  const int far_iters = std::max(1, static_cast<int>(std::lround(iters * s.far_iteration_fraction)));
  const bool shock_available = length(s.gravity_mps2) > 0.0 && iters > 1 && end - begin > 1;
  const int shock_iters = std::max(1, iters / 2);
  // Warm start. The shock sweeps' impulses are warm started too, on the upper body alone (as
  // they were applied): without it each step's shock sweeps rebuilt the whole weight of the
  // upper body from zero in two Gauss-Seidel sweeps over its four corners, whose fixed order
  // left it a residual spin every step (at low: 0.01 rad/s, a 5 mm/s sideways creep, tilt).
  for (std::uint32_t k = begin; k < end; ++k) {
    SolverContact& c = contacts[contact_order[k]];
    apply(c, c.n * c.ln + c.t1 * c.lt1 + c.t2 * c.lt2, false, false, false);
    const bool gets_shock = shock_available && c.lower != 0 && (!c.far || far_iters > iters - shock_iters);
    if (gets_shock) {
      apply(c, c.n * c.sn + c.t1 * c.st1 + c.t2 * c.st2, c.lower == 1, c.lower == 2, false);
    } else {
      c.sn = c.st1 = c.st2 = 0.0;
    }
  }
  bool island_pseudo = false;
  for (std::uint32_t k = begin; k < end && !island_pseudo; ++k) {
    const SolverContact& c = contacts[contact_order[k]];
    island_pseudo = c.target_pseudo != 0.0 || c.pull;
  }
  thread_local std::vector<std::uint32_t> by_height;
  std::uint64_t count = 0;
  for (int it = 0; it < iters; ++it) {
    const bool shock = shock_available && it >= iters - shock_iters;
    if (shock && it == iters - shock_iters) {
      by_height.assign(contact_order.begin() + begin, contact_order.begin() + end);
      std::stable_sort(by_height.begin(), by_height.end(), [&](std::uint32_t x, std::uint32_t y) {
        return contacts[x].height < contacts[y].height;
      });
    }
    for (std::uint32_t k = begin; k < end; ++k) {
      SolverContact& c = contacts[shock ? by_height[k - begin] : contact_order[k]];
      if (c.far && it >= far_iters) continue;
      ++count;
      const bool a_fixed = shock && c.lower == 1;
      const bool b_fixed = shock && c.lower == 2;
      const bool use_shock = a_fixed || b_fixed;
      const double m_n = use_shock ? c.shock_n : c.mass_n;
      const double m_t1 = use_shock ? c.shock_t1 : c.mass_t1;
      const double m_t2 = use_shock ? c.shock_t2 : c.mass_t2;
      auto normal = [&]() {
        const double vn = dot(rel(c, false), c.n);
        const double ln = std::max(c.ln - m_n * (vn - c.target_vn), 0.0);
        apply(c, c.n * (ln - c.ln), a_fixed, b_fixed, false);
        return ln;
      };
      auto friction = [&](double normal_impulse) {
        const Vec3 v = rel(c, false);
        double n1 = c.lt1 - m_t1 * dot(v, c.t1);
        double n2 = c.lt2 - m_t2 * dot(v, c.t2);
        const double limit = c.mu * normal_impulse;
        const double mag = std::sqrt(n1 * n1 + n2 * n2);
        if (mag > limit) {
          const double f = mag > 0.0 ? limit / mag : 0.0;
          n1 *= f;
          n2 *= f;
        }
        apply(c, c.t1 * (n1 - c.lt1) + c.t2 * (n2 - c.lt2), a_fixed, b_fixed, false);
        return std::pair{n1, n2};
      };
      if (!use_shock) {
        // Friction first (Box2D's order), limited by the current normal impulse.
        std::tie(c.lt1, c.lt2) = friction(c.ln);
        c.ln = normal();
      } else {
        // Shock sweep: normal first, then friction limited by the total normal impulse (the
        // two-sided one under a heavy body converges slowly). Its one-sided impulses are
        // accumulated apart (sn, st), so that the totals ln + sn and lt + st are clamped.
        const double vn = dot(rel(c, false), c.n);
        const double total = std::max(c.ln + c.sn - m_n * (vn - c.target_vn), 0.0);
        apply(c, c.n * (total - c.ln - c.sn), a_fixed, b_fixed, false);
        c.sn = total - c.ln;
        const Vec3 v = rel(c, false);
        double f1 = c.lt1 + c.st1 - m_t1 * dot(v, c.t1);
        double f2 = c.lt2 + c.st2 - m_t2 * dot(v, c.t2);
        const double limit = c.mu * total;
        const double mag = std::sqrt(f1 * f1 + f2 * f2);
        if (mag > limit) {
          const double f = mag > 0.0 ? limit / mag : 0.0;
          f1 *= f;
          f2 *= f;
        }
        apply(c, c.t1 * (f1 - c.lt1 - c.st1) + c.t2 * (f2 - c.lt2 - c.st2), a_fixed, b_fixed, false);
        c.st1 = f1 - c.lt1;
        c.st2 = f2 - c.lt2;
      }
      // Split impulse: pseudo-velocities that push penetrating bodies apart.
      // Every contact of an island takes part once any of them pushes or pulls, so a push
      // cannot drive a body through a contact that has no penetration of its own.
      if (island_pseudo) {
        const double vn = dot(rel(c, true), c.n);
        const double unclamped = c.lp - m_n * (vn - c.target_pseudo);
        const double lp = c.pull ? unclamped : std::max(unclamped, 0.0);
        apply(c, c.n * (lp - c.lp), a_fixed, b_fixed, true);
        c.lp = lp;
      }
    }
  }
  // Restitution phase.
  for (std::uint32_t k = begin; k < end; ++k) {
    const SolverContact& c = contacts[contact_order[k]];
    if (c.bounce_armed && c.ln > 0.0) apply(c, c.n * (c.restitution * c.ln), false, false, false);
  }
  *solves += count;
}

void World::Impl::build_islands() {
  // Islands: union-find over dynamic bodies joined by contacts.
  const std::size_t n = size();
  parent.resize(n);
  std::iota(parent.begin(), parent.end(), 0u);
  for (const SolverContact& c : contacts) {
    if (c.b == kNoBody) continue;
    const std::uint32_t ra = find(c.a), rb = find(c.b);
    if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
  }
  // Island index per root, in order of first contact (deterministic).
  island_order.assign(n, kNoBody);
  std::uint32_t islands = 0;
  contact_island.resize(contacts.size());
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const std::uint32_t r = find(contacts[k].a);
    if (island_order[r] == kNoBody) island_order[r] = islands++;
    contact_island[k] = island_order[r];
  }
  island_start.assign(islands + 1, 0);
  for (std::uint32_t isl : contact_island) ++island_start[isl + 1];
  for (std::uint32_t k = 0; k < islands; ++k) island_start[k + 1] += island_start[k];
  contact_order.resize(contacts.size());
  parent.assign(island_start.begin(), island_start.end() - 1);  // reused as fill pointers
  for (std::uint32_t k = 0; k < contacts.size(); ++k) contact_order[parent[contact_island[k]]++] = k;
  // Chunks of whole islands with at least kContactsPerChunk contacts each (the last may have
  // fewer): the unit of parallel work. Islands share no body, so the results do not depend on
  // which thread solves which chunk.
  chunk_start.assign(1, 0);
  for (std::uint32_t k = 0; k < islands; ++k) {
    if (island_start[k + 1] - island_start[chunk_start.back()] >= kContactsPerChunk || k + 1 == islands) {
      chunk_start.push_back(k + 1);
    }
  }
}

void World::Impl::integrate(double h, int nt) {
  // Velocities back from the solver, then positions and orientations (symplectic Euler, with
  // the split-impulse pseudo-velocities).
  const auto n = static_cast<std::int64_t>(size());
#pragma omp parallel for schedule(dynamic, kBodiesPerChunk) num_threads(nt) if (nt > 1)
  for (std::int64_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const SolverBody& b = sb[i];
    vx[i] = b.v.x; vy[i] = b.v.y; vz[i] = b.v.z;
    wx[i] = b.w.x; wy[i] = b.w.y; wz[i] = b.w.z;
    px[i] += (b.v.x + b.pv.x) * h;
    py[i] += (b.v.y + b.pv.y) * h;
    pz[i] += (b.v.z + b.pv.z) * h;
    // q' = q + h/2 (0, w) q, then renormalise.
    const double ox = (b.w.x + b.pw.x) * 0.5 * h, oy = (b.w.y + b.pw.y) * 0.5 * h, oz = (b.w.z + b.pw.z) * 0.5 * h;
    const double w0 = qw[i], x0 = qx[i], y0 = qy[i], z0 = qz[i];
    const double w1 = w0 - ox * x0 - oy * y0 - oz * z0;
    const double x1 = x0 + ox * w0 + oy * z0 - oz * y0;
    const double y1 = y0 - ox * z0 + oy * w0 + oz * x0;
    const double z1 = z0 + ox * y0 - oy * x0 + oz * w0;
    const double inv = 1.0 / std::sqrt(w1 * w1 + x1 * x1 + y1 * y1 + z1 * z1);
    qw[i] = w1 * inv; qx[i] = x1 * inv; qy[i] = y1 * inv; qz[i] = z1 * inv;
  }
}

void World::Impl::substep(double h) {
  const std::size_t n = size();
  // Forces (keeping the velocities before them), bounds, inertia, the solver's body array.
  prepare_bodies(h, phase_threads(n, kMinBodiesPerThread), true);
  collide_all(h);
  counters.contacts += contacts.size();
  last_contact_count = contacts.size();
  max_pen = 0.0;
  for (const SolverContact& c : contacts) max_pen = std::max(max_pen, -c.separation);

  build_islands();
  const std::uint32_t chunks = static_cast<std::uint32_t>(chunk_start.size() - 1);
  const int solve_threads = phase_threads(contacts.size() * static_cast<std::size_t>(plan.velocity_iterations),
                                          kMinContactSweepsPerThread, chunks);
  std::uint64_t solves = 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(solve_threads) reduction(+ : solves) if (solve_threads > 1)
  for (std::int64_t ch = 0; ch < static_cast<std::int64_t>(chunks); ++ch) {
    for (std::uint32_t isl = chunk_start[ch]; isl < chunk_start[ch + 1]; ++isl) solve_island(isl, &solves);
  }
  counters.contact_solves += solves;
  integrate(h, phase_threads(n, kMinBodiesPerThread));
  // The contacts become the next sub-step's warm start (swapped, not copied).
  store_warm_start();
  counters.body_updates += n;
  ++counters.substeps;
}

void World::Impl::tune(double wall_s, bool probe, std::uint64_t window_pos) {
  if (!probe) {
    tuner_chosen[window_pos % 2] = wall_s;
  } else {
    tuner_probe += wall_s;
    if (window_pos == kTuneWindow - 1) {
      // The probes against the two steps just before them, in the chosen mode.
      if (tuner_probe < kTuneSwitch * (tuner_chosen[0] + tuner_chosen[1])) tuner_serial = !tuner_serial;
      tuner_probe = 0.0;
    }
  }
  ++tuner_steps;
}

void World::Impl::off_step(double dt) {
  const std::size_t n = size();
  const Vec3 g = s.gravity_mps2;
  for (std::size_t i = 0; i < n; ++i) {
    if (dyn[i] == 0.0) continue;
    vx[i] += g.x * dt; vy[i] += g.y * dt; vz[i] += g.z * dt;
    px[i] += vx[i] * dt; py[i] += vy[i] * dt; pz[i] += vz[i] * dt;
  }
  prepare_bodies(dt, 1, false);
  const AabbSoa boxes{min_x.data(), min_y.data(), min_z.data(), max_x.data(), max_y.data(),
                      max_z.data(), is_static.data(), n};
  grid.find_pairs(boxes, phase_threads(n, kMinBodiesPerThread), &pairs);
  counters.broad_tests += grid.tests();
  std::size_t touching = 0;
  for (const auto& [i, j] : pairs) {
    // Axis of least overlap.
    const double ov[3] = {std::min(max_x[i], max_x[j]) - std::max(min_x[i], min_x[j]),
                          std::min(max_y[i], max_y[j]) - std::max(min_y[i], min_y[j]),
                          std::min(max_z[i], max_z[j]) - std::max(min_z[i], min_z[j])};
    const int axis = ov[0] <= ov[1] && ov[0] <= ov[2] ? 0 : (ov[1] <= ov[2] ? 1 : 2);
    double* p[3] = {px.data(), py.data(), pz.data()};
    double* v[3] = {vx.data(), vy.data(), vz.data()};
    const double dir = p[axis][j] >= p[axis][i] ? 1.0 : -1.0;  // from i towards j
    const double e = std::max(rest[i], rest[j]);
    ++touching;
    if (dyn[i] > 0.0 && dyn[j] > 0.0) {
      p[axis][i] -= dir * 0.5 * ov[axis];
      p[axis][j] += dir * 0.5 * ov[axis];
      if ((v[axis][i] - v[axis][j]) * dir > 0.0) {  // approaching: equal-mass exchange
        const double u = 0.5 * (v[axis][i] + v[axis][j]);
        const double vi = v[axis][i], vj = v[axis][j];
        v[axis][i] = u - e * (vi - u);
        v[axis][j] = u - e * (vj - u);
      }
    } else {
      const std::size_t m = dyn[i] > 0.0 ? i : j;
      const double out = m == i ? -dir : dir;  // push the dynamic one away from the static one
      p[axis][m] += out * ov[axis];
      if (v[axis][m] * out < 0.0) v[axis][m] = -e * v[axis][m];
    }
  }
  if (s.room_walls) {
    for (std::size_t i = 0; i < n; ++i) {
      if (dyn[i] == 0.0) continue;
      double* p[3] = {&px[i], &py[i], &pz[i]};
      double* v[3] = {&vx[i], &vy[i], &vz[i]};
      const double lo[3] = {min_x[i] + 0.5 * s.linear_slop_m, min_y[i] + 0.5 * s.linear_slop_m,
                            min_z[i] + 0.5 * s.linear_slop_m};
      const double hi[3] = {max_x[i] - 0.5 * s.linear_slop_m, max_y[i] - 0.5 * s.linear_slop_m,
                            max_z[i] - 0.5 * s.linear_slop_m};
      for (int a = 0; a < 3; ++a) {
        if (lo[a] < -half) {
          *p[a] += -half - lo[a];
          if (*v[a] < 0.0) *v[a] = -rest[i] * *v[a];
          ++touching;
        } else if (hi[a] > half) {
          *p[a] -= hi[a] - half;
          if (*v[a] > 0.0) *v[a] = -rest[i] * *v[a];
          ++touching;
        }
      }
    }
  }
  contacts.clear();
  last_contact_count = 0;
  max_pen = 0.0;
  counters.contacts += touching;
  counters.narrow_tests += pairs.size();
  counters.body_updates += n;
  ++counters.substeps;
}

World::World(const PhysicsSettings& settings) : impl_(std::make_unique<Impl>()) {
  settings.check();
  impl_->s = settings;
  impl_->plan = plan_for(settings.level);
  impl_->half = 0.5 * settings.room_size_m;
}
World::World(const World& o) : impl_(std::make_unique<Impl>(*o.impl_)) {}
World& World::operator=(const World& o) {
  if (this != &o) impl_ = std::make_unique<Impl>(*o.impl_);
  return *this;
}
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;
World::~World() = default;

BodyId World::add_body(const BodyDesc& desc) {
  const std::string problems = desc.validate();
  if (!problems.empty()) throw std::invalid_argument("physics body: " + problems);
  Impl& m = *impl_;
  if (m.size() >= kMaxBodies) throw std::invalid_argument("physics body: too many bodies (limit 16777208)");
  if (m.s.room_walls) {
    for (int a = 0; a < 3; ++a) {
      if (std::fabs(desc.position_m[a]) > m.half) {
        std::ostringstream msg;
        msg << "physics body: position_m (" << desc.position_m.x << ", " << desc.position_m.y << ", "
            << desc.position_m.z << ") lies outside the room of edge " << m.s.room_size_m;
        throw std::invalid_argument(msg.str());
      }
    }
  }
  const bool sphere = desc.shape == Shape::kSphere;
  const double mass = desc.mass_kg;
  const bool stat = mass == 0.0;
  const Vec3 he = desc.half_extents_m;
  double ix, iy, iz;
  if (sphere) {
    ix = iy = iz = 0.4 * mass * desc.radius_m * desc.radius_m;
  } else {
    ix = mass * (he.y * he.y + he.z * he.z) / 3.0;
    iy = mass * (he.x * he.x + he.z * he.z) / 3.0;
    iz = mass * (he.x * he.x + he.y * he.y) / 3.0;
  }
  const Quat q = normalized(desc.orientation);
  m.shape.push_back(static_cast<std::uint8_t>(desc.shape));
  m.is_static.push_back(stat ? 1 : 0);
  m.radius.push_back(desc.radius_m);
  m.hx.push_back(he.x); m.hy.push_back(he.y); m.hz.push_back(he.z);
  m.bound_radius.push_back(sphere ? desc.radius_m : length(he));
  m.mass.push_back(mass);
  m.inv_mass.push_back(stat ? 0.0 : 1.0 / mass);
  m.dyn.push_back(stat ? 0.0 : 1.0);
  m.inv_ix.push_back(stat ? 0.0 : 1.0 / ix);
  m.inv_iy.push_back(stat ? 0.0 : 1.0 / iy);
  m.inv_iz.push_back(stat ? 0.0 : 1.0 / iz);
  m.px.push_back(desc.position_m.x); m.py.push_back(desc.position_m.y); m.pz.push_back(desc.position_m.z);
  m.qw.push_back(q.w); m.qx.push_back(q.x); m.qy.push_back(q.y); m.qz.push_back(q.z);
  const Vec3 v = stat ? Vec3{} : desc.velocity_mps;
  const Vec3 w = stat ? Vec3{} : desc.angular_velocity_radps;
  m.vx.push_back(v.x); m.vy.push_back(v.y); m.vz.push_back(v.z);
  m.wx.push_back(w.x); m.wy.push_back(w.y); m.wz.push_back(w.z);
  for (auto* a : {&m.fx, &m.fy, &m.fz, &m.tx, &m.ty, &m.tz,
                  &m.v0x, &m.v0y, &m.v0z, &m.w0x, &m.w0y, &m.w0z, &m.min_x, &m.min_y, &m.min_z, &m.max_x, &m.max_y, &m.max_z, &m.motion}) {
    a->push_back(0.0);
  }
  m.mu_s.push_back(desc.material.static_friction);
  m.mu_k.push_back(desc.material.kinetic_friction);
  m.rest.push_back(desc.material.restitution);
  m.rot.push_back(q.to_mat3());
  m.inv_i_world.push_back(Sym3{});
  return static_cast<BodyId>(m.size() - 1);
}

void World::apply_force(BodyId id, const Vec3& f) {
  impl_->fx.at(id) += f.x; impl_->fy[id] += f.y; impl_->fz[id] += f.z;
}
void World::apply_torque(BodyId id, const Vec3& t) {
  impl_->tx.at(id) += t.x; impl_->ty[id] += t.y; impl_->tz[id] += t.z;
}

void World::step(double dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) {
    throw std::invalid_argument("physics step: dt must be finite and positive, got " + std::to_string(dt_s));
  }
  Impl& m = *impl_;
  m.want_threads = thread_count(m.s.threads);
  const bool tune = m.want_threads > 1 && m.s.adapt_threads;
  const std::uint64_t window_pos = m.tuner_steps % kTuneWindow;
  const bool probe = tune && window_pos >= kTuneWindow - kTuneProbeSteps;
  const bool serial = tune && m.tuner_serial != probe;
  m.step_threads = serial ? 1 : m.want_threads;
  const std::uint64_t parallel_before = m.counters.parallel_regions;
  const auto t0 = std::chrono::steady_clock::now();
  if (m.plan.newtonian) {
    const double h = dt_s / m.plan.substeps;
    for (int k = 0; k < m.plan.substeps; ++k) m.substep(h);
  } else {
    m.off_step(dt_s);
  }
  if (m.counters.parallel_regions != parallel_before) {  // a step with work for several threads
    if (serial) ++m.counters.serial_steps;
    if (tune) m.tune(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), probe, window_pos);
  }
  for (auto* a : {&m.fx, &m.fy, &m.fz, &m.tx, &m.ty, &m.tz}) std::fill(a->begin(), a->end(), 0.0);
  m.time += dt_s;
  ++m.counters.steps;
}

std::size_t World::body_count() const { return impl_->size(); }
Vec3 World::position(BodyId id) const { return {impl_->px.at(id), impl_->py[id], impl_->pz[id]}; }
Quat World::orientation(BodyId id) const {
  return {impl_->qw.at(id), impl_->qx[id], impl_->qy[id], impl_->qz[id]};
}
Vec3 World::velocity(BodyId id) const { return {impl_->vx.at(id), impl_->vy[id], impl_->vz[id]}; }
Vec3 World::angular_velocity(BodyId id) const { return {impl_->wx.at(id), impl_->wy[id], impl_->wz[id]}; }
double World::mass(BodyId id) const { return impl_->mass.at(id); }
void World::set_velocity(BodyId id, const Vec3& v) {
  if (impl_->dyn.at(id) == 0.0) return;
  impl_->vx[id] = v.x; impl_->vy[id] = v.y; impl_->vz[id] = v.z;
}

double World::kinetic_energy_j() const {
  const Impl& m = *impl_;
  double e = 0.0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (m.dyn[i] == 0.0) continue;
    const Vec3 v = m.vel(static_cast<std::uint32_t>(i));
    // Angular energy in the body frame: 1/2 sum I_k w_k^2.
    const Mat3 r = Quat{m.qw[i], m.qx[i], m.qy[i], m.qz[i]}.to_mat3();
    const Vec3 wl = r.transpose_times(m.ang(static_cast<std::uint32_t>(i)));
    e += 0.5 * m.mass[i] * dot(v, v) +
         0.5 * (wl.x * wl.x / m.inv_ix[i] + wl.y * wl.y / m.inv_iy[i] + wl.z * wl.z / m.inv_iz[i]);
  }
  return e;
}

std::size_t World::contact_count() const { return impl_->last_contact_count; }
double World::max_penetration_m() const { return impl_->max_pen; }
double World::time_s() const { return impl_->time; }
const PhysicsSettings& World::settings() const { return impl_->s; }
const WorkCounters& World::counters() const { return impl_->counters; }
void World::reset_counters() { impl_->counters = WorkCounters{}; }

}  // namespace frameplan::sim::physics
