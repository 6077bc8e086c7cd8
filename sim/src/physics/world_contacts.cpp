// Contacts: every pair the broad phase finds tested, its manifold made and warm started
// from the last step's impulses (world_impl.h).
#include "world_impl.h"

namespace frameplan::sim::physics {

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
  c.mass_n = both[0];
  c.mass_t1 = both[1];
  c.mass_t2 = both[2];
  c.shock_n = upper_only[0];
  c.shock_t1 = upper_only[1];
  c.shock_t2 = upper_only[2];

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
    c.target_pseudo =
        sep < -s.linear_slop_m ? s.position_correction * (-sep - s.linear_slop_m) / h : 0.0;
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
  const AabbSoa boxes{min_x.data(), min_y.data(), min_z.data(),     max_x.data(),
                      max_y.data(), max_z.data(), is_static.data(), size()};
  const int broad_threads = phase_threads(size(), kMinBodiesPerThread);
  grid.find_pairs(boxes, broad_threads, &pairs);
  counters.broad_tests += grid.tests();
  // Pair chunks, then chunks of bodies against the room's faces: the same order as one loop
  // over the pairs followed by one over the bodies.
  const auto n_pairs = static_cast<std::int64_t>(pairs.size());
  const auto n_bodies = static_cast<std::int64_t>(size());
  const std::int64_t pair_chunks = (n_pairs + kPairsPerChunk - 1) / kPairsPerChunk;
  const std::int64_t wall_chunks =
      s.room_walls ? (n_bodies + kBodiesPerChunk - 1) / kBodiesPerChunk : 0;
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
        for (int p = 0; p < m.count; ++p)
          make_contact(i, j, j, m.normal, m.points[p], m.count == 1, h, &out);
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
          make_contact(i, kNoBody, kMaxBodies + static_cast<std::uint32_t>(w), m.normal,
                       m.points[p], m.count == 1, h, &out);
        }
      }
    }
  }
  counters.narrow_tests += narrow;
  contacts.clear();
  for (const auto& c : chunk_contacts)
    contacts.insert(contacts.end(), c.items.begin(), c.items.end());
}

}  // namespace frameplan::sim::physics
