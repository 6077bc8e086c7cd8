// Islands of touching bodies and the sequential-impulse solver run on each (world_impl.h).
#include "world_impl.h"

namespace frameplan::sim::physics {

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
  const int far_iters =
      std::max(1, static_cast<int>(std::lround(iters * s.far_iteration_fraction)));
  const bool shock_available = length(s.gravity_mps2) > 0.0 && iters > 1 && end - begin > 1;
  const int shock_iters = std::max(1, iters / 2);
  // Warm start. The shock sweeps' impulses are warm started too, on the upper body alone (as
  // they were applied): without it each step's shock sweeps rebuilt the whole weight of the
  // upper body from zero in two Gauss-Seidel sweeps over its four corners, whose fixed order
  // left it a residual spin every step (at low: 0.01 rad/s, a 5 mm/s sideways creep, tilt).
  for (std::uint32_t k = begin; k < end; ++k) {
    SolverContact& c = contacts[contact_order[k]];
    apply(c, c.n * c.ln + c.t1 * c.lt1 + c.t2 * c.lt2, false, false, false);
    const bool gets_shock =
        shock_available && c.lower != 0 && (!c.far || far_iters > iters - shock_iters);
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
        apply(c, c.t1 * (f1 - c.lt1 - c.st1) + c.t2 * (f2 - c.lt2 - c.st2), a_fixed, b_fixed,
              false);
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
  for (std::uint32_t k = 0; k < contacts.size(); ++k)
    contact_order[parent[contact_island[k]]++] = k;
  // Chunks of whole islands with at least kContactsPerChunk contacts each (the last may have
  // fewer): the unit of parallel work. Islands share no body, so the results do not depend on
  // which thread solves which chunk.
  chunk_start.assign(1, 0);
  for (std::uint32_t k = 0; k < islands; ++k) {
    if (island_start[k + 1] - island_start[chunk_start.back()] >= kContactsPerChunk ||
        k + 1 == islands) {
      chunk_start.push_back(k + 1);
    }
  }
}

}  // namespace frameplan::sim::physics
