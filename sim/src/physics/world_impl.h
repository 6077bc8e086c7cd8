// The physics world's state (world.h: World::Impl), shared by the files that step it:
// world.cpp (bodies, integration, the thread tuner, the public interface),
// world_contacts.cpp (contacts from the broad phase, warm started) and world_solver.cpp
// (islands and their solver). Private to sim/src/physics.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

#include "frameplan/sim/physics/world.h"

#ifdef _OPENMP
#include <omp.h>
#endif

#include "../threads.h"
#include "frameplan/sim/physics/broad_phase.h"
#include "frameplan/sim/physics/collision.h"

namespace frameplan::sim::physics {
namespace world_detail {

constexpr std::uint32_t kNoBody = 0xFFFFFFFFu;
constexpr std::uint32_t kMaxBodies = (1u << 24) - 8;  // body ids share 24 bits of a contact key
constexpr double kShockNormal = 0.7;                  // |n . up| above which a contact is "support"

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
inline Vec3 mul(const Sym3& m, const Vec3& v) {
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
  std::uint8_t lower = 0;            // shock sweep: 1 = a is the lower body, 2 = b is
  bool far = false;
  std::uint64_t key = 0;
  Vec3 n, t1, t2, ra, rb;
  double mass_n = 0, mass_t1 = 0, mass_t2 = 0;     // both bodies
  double shock_n = 0, shock_t1 = 0, shock_t2 = 0;  // upper body only
  double mu = 0, target_vn = 0, target_pseudo = 0, separation = 0, height = 0, restitution = 0;
  bool bounce_armed = false;  // gets a restitution impulse after the iterations
  bool pull = false;          // pseudo-impulse may be negative (time-of-impact correction)
  double ln = 0, lt1 = 0, lt2 = 0, lp = 0;  // accumulated impulses: both bodies
  double sn = 0, st1 = 0, st2 = 0;          // accumulated shock-sweep impulses: upper body only
};

// Threads for `work` items when each thread should get at least `per_thread` of them.
inline int threads_for(int max_threads, std::size_t work, std::size_t per_thread) {
  return static_cast<int>(
      std::clamp<std::size_t>(work / per_thread, 1, static_cast<std::size_t>(max_threads)));
}

template <typename T>
struct alignas(64) ChunkOut {  // one cache line apart: threads never share a vector's header
  std::vector<T> items;
};

inline Vec3 any_perpendicular(const Vec3& n) {
  const Vec3 t = std::fabs(n.x) < 0.57 ? cross(n, Vec3{1, 0, 0}) : cross(n, Vec3{0, 1, 0});
  return normalized(t);
}

inline std::uint64_t contact_key(std::uint32_t a, std::uint32_t b_or_wall, std::uint16_t feature) {
  return (static_cast<std::uint64_t>(a) << 40) | (static_cast<std::uint64_t>(b_or_wall) << 16) |
         feature;
}

}  // namespace world_detail

using namespace world_detail;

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
  std::vector<ChunkOut<SolverContact>>
      chunk_contacts;  // narrow phase: pair chunks, then wall chunks
  std::vector<SolverContact> contacts;
  std::size_t last_contact_count = 0;
  std::vector<SolverBody> sb;
  std::vector<std::uint32_t> parent, island_start, island_order, contact_order, contact_island,
      chunk_start;

  // Warm start: open-addressing table of the previous sub-step's contacts.
  std::vector<std::uint64_t> ws_keys;  // key + 1; 0 = empty
  std::vector<std::uint32_t> ws_index;
  std::vector<SolverContact> ws_contacts;

  // Threads. want_threads: settings.threads resolved; step_threads: the thread tuner's cap for
  // this step (World::step), 1 or want_threads.
  int want_threads = 1, step_threads = 1;
  bool tuner_serial = false;        // the tuner has chosen one thread
  std::uint64_t tuner_steps = 0;    // steps with parallel work so far
  double tuner_chosen[2] = {0, 0};  // wall time of the last two steps in the chosen mode
  double tuner_probe = 0;           // wall time of the probe steps (the other mode)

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
    return {static_cast<Shape>(shape[i]),
            {px[i], py[i], pz[i]},
            rot[i],
            radius[i],
            {hx[i], hy[i], hz[i]}};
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
                    const ContactPoint& cp, bool single_point, double h,
                    std::vector<SolverContact>* out) const;
  void collide_all(double h);
  void build_islands();
  void solve_island(std::uint32_t island, std::uint64_t* solves);
  void integrate(double h, int nt);
  void tune(double wall_s, bool probe, std::uint64_t window_pos);
  void substep(double h);
  void off_step(double dt);
};

}  // namespace frameplan::sim::physics
