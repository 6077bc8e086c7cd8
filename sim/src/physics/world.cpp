// The physics world stepped (world.h): the bodies prepared, the substeps (contacts, islands,
// integration), the thread tuner, the level "off" rules, and the public interface.
#include "world_impl.h"

namespace frameplan::sim::physics {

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
      v0x[i] = vx[i];
      v0y[i] = vy[i];
      v0z[i] = vz[i];
      w0x[i] = wx[i];
      w0y[i] = wy[i];
      w0z[i] = wz[i];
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
        return r.m[a][0] * d[0] * r.m[b][0] + r.m[a][1] * d[1] * r.m[b][1] +
               r.m[a][2] * d[2] * r.m[b][2];
      };
      m = {e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2)};
      if (tx[i] != 0.0 || ty[i] != 0.0 || tz[i] != 0.0) {
        const Vec3 dw = mul(m, Vec3{tx[i], ty[i], tz[i]}) * h;
        wx[i] += dw.x;
        wy[i] += dw.y;
        wz[i] += dw.z;
      }
    } else {
      inv_i_world[i] = Sym3{};
    }
    Vec3 ext;
    if (shape[i] == static_cast<std::uint8_t>(Shape::kSphere)) {
      ext = {radius[i], radius[i], radius[i]};
    } else {
      for (int a = 0; a < 3; ++a) {
        ext[a] = std::fabs(r.m[a][0]) * hx[i] + std::fabs(r.m[a][1]) * hy[i] +
                 std::fabs(r.m[a][2]) * hz[i];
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

void World::Impl::integrate(double h, int nt) {
  // Velocities back from the solver, then positions and orientations (symplectic Euler, with
  // the split-impulse pseudo-velocities).
  const auto n = static_cast<std::int64_t>(size());
#pragma omp parallel for schedule(dynamic, kBodiesPerChunk) num_threads(nt) if (nt > 1)
  for (std::int64_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const SolverBody& b = sb[i];
    vx[i] = b.v.x;
    vy[i] = b.v.y;
    vz[i] = b.v.z;
    wx[i] = b.w.x;
    wy[i] = b.w.y;
    wz[i] = b.w.z;
    px[i] += (b.v.x + b.pv.x) * h;
    py[i] += (b.v.y + b.pv.y) * h;
    pz[i] += (b.v.z + b.pv.z) * h;
    // q' = q + h/2 (0, w) q, then renormalise.
    const double ox = (b.w.x + b.pw.x) * 0.5 * h, oy = (b.w.y + b.pw.y) * 0.5 * h,
                 oz = (b.w.z + b.pw.z) * 0.5 * h;
    const double w0 = qw[i], x0 = qx[i], y0 = qy[i], z0 = qz[i];
    const double w1 = w0 - ox * x0 - oy * y0 - oz * z0;
    const double x1 = x0 + ox * w0 + oy * z0 - oz * y0;
    const double y1 = y0 - ox * z0 + oy * w0 + oz * x0;
    const double z1 = z0 + ox * y0 - oy * x0 + oz * w0;
    const double inv = 1.0 / std::sqrt(w1 * w1 + x1 * x1 + y1 * y1 + z1 * z1);
    qw[i] = w1 * inv;
    qx[i] = x1 * inv;
    qy[i] = y1 * inv;
    qz[i] = z1 * inv;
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
  const int solve_threads =
      phase_threads(contacts.size() * static_cast<std::size_t>(plan.velocity_iterations),
                    kMinContactSweepsPerThread, chunks);
  std::uint64_t solves = 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(solve_threads) reduction(+ : solves) if (solve_threads > 1)
  for (std::int64_t ch = 0; ch < static_cast<std::int64_t>(chunks); ++ch) {
    for (std::uint32_t isl = chunk_start[ch]; isl < chunk_start[ch + 1]; ++isl)
      solve_island(isl, &solves);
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
      if (tuner_probe < kTuneSwitch * (tuner_chosen[0] + tuner_chosen[1]))
        tuner_serial = !tuner_serial;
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
    vx[i] += g.x * dt;
    vy[i] += g.y * dt;
    vz[i] += g.z * dt;
    px[i] += vx[i] * dt;
    py[i] += vy[i] * dt;
    pz[i] += vz[i] * dt;
  }
  prepare_bodies(dt, 1, false);
  const AabbSoa boxes{min_x.data(), min_y.data(), min_z.data(),     max_x.data(),
                      max_y.data(), max_z.data(), is_static.data(), n};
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
  if (m.size() >= kMaxBodies)
    throw std::invalid_argument("physics body: too many bodies (limit 16777208)");
  if (m.s.room_walls) {
    for (int a = 0; a < 3; ++a) {
      if (std::fabs(desc.position_m[a]) > m.half) {
        std::ostringstream msg;
        msg << "physics body: position_m (" << desc.position_m.x << ", " << desc.position_m.y
            << ", " << desc.position_m.z << ") lies outside the room of edge " << m.s.room_size_m;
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
  m.hx.push_back(he.x);
  m.hy.push_back(he.y);
  m.hz.push_back(he.z);
  m.bound_radius.push_back(sphere ? desc.radius_m : length(he));
  m.mass.push_back(mass);
  m.inv_mass.push_back(stat ? 0.0 : 1.0 / mass);
  m.dyn.push_back(stat ? 0.0 : 1.0);
  m.inv_ix.push_back(stat ? 0.0 : 1.0 / ix);
  m.inv_iy.push_back(stat ? 0.0 : 1.0 / iy);
  m.inv_iz.push_back(stat ? 0.0 : 1.0 / iz);
  m.px.push_back(desc.position_m.x);
  m.py.push_back(desc.position_m.y);
  m.pz.push_back(desc.position_m.z);
  m.qw.push_back(q.w);
  m.qx.push_back(q.x);
  m.qy.push_back(q.y);
  m.qz.push_back(q.z);
  const Vec3 v = stat ? Vec3{} : desc.velocity_mps;
  const Vec3 w = stat ? Vec3{} : desc.angular_velocity_radps;
  m.vx.push_back(v.x);
  m.vy.push_back(v.y);
  m.vz.push_back(v.z);
  m.wx.push_back(w.x);
  m.wy.push_back(w.y);
  m.wz.push_back(w.z);
  for (auto* a : {&m.fx, &m.fy, &m.fz, &m.tx, &m.ty, &m.tz, &m.v0x, &m.v0y, &m.v0z, &m.w0x, &m.w0y,
                  &m.w0z, &m.min_x, &m.min_y, &m.min_z, &m.max_x, &m.max_y, &m.max_z, &m.motion}) {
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
  impl_->fx.at(id) += f.x;
  impl_->fy[id] += f.y;
  impl_->fz[id] += f.z;
}
void World::apply_torque(BodyId id, const Vec3& t) {
  impl_->tx.at(id) += t.x;
  impl_->ty[id] += t.y;
  impl_->tz[id] += t.z;
}

void World::step(double dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) {
    throw std::invalid_argument("physics step: dt must be finite and positive, got " +
                                std::to_string(dt_s));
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
    if (tune)
      m.tune(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), probe,
             window_pos);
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
Vec3 World::angular_velocity(BodyId id) const {
  return {impl_->wx.at(id), impl_->wy[id], impl_->wz[id]};
}
double World::mass(BodyId id) const { return impl_->mass.at(id); }
void World::set_velocity(BodyId id, const Vec3& v) {
  if (impl_->dyn.at(id) == 0.0) return;
  impl_->vx[id] = v.x;
  impl_->vy[id] = v.y;
  impl_->vz[id] = v.z;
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
