#include "frameplan/sim/physics/scenes.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "frameplan/sim/random.h"

namespace frameplan::sim::physics {

void SphereRoomScene::check() const {
  std::ostringstream out;
  if (bodies < 0) out << "bodies must be >= 0\n";
  if (!(std::isfinite(room_size_m) && room_size_m > 0)) out << "room_size_m must be finite and positive\n";
  if (!(std::isfinite(radius_m) && radius_m > 0)) out << "radius_m must be finite and positive\n";
  if (!(std::isfinite(max_speed_mps) && max_speed_mps >= 0)) out << "max_speed_mps must be finite and >= 0\n";
  if (!(std::isfinite(fill_height_fraction) && fill_height_fraction > 0 && fill_height_fraction <= 1)) {
    out << "fill_height_fraction must be in (0, 1]\n";
  }
  if (std::isfinite(room_size_m) && std::isfinite(radius_m) && std::isfinite(fill_height_fraction) &&
      bodies > 0 && radius_m > 0 && room_size_m > 4 * radius_m) {
    // Jittered lattice capacity: one sphere per cell of edge 2.5 r.
    const double cell = 2.5 * radius_m;
    const auto per_axis = static_cast<long long>((room_size_m - 2 * radius_m) / cell);
    const auto layers = std::max(1LL, static_cast<long long>(per_axis * fill_height_fraction));
    if (per_axis < 1 || per_axis * per_axis * layers < bodies) {
      out << "the room cannot hold " << bodies << " spheres of radius " << radius_m << '\n';
    }
  } else if (bodies > 0 && std::isfinite(room_size_m) && std::isfinite(radius_m) && room_size_m <= 4 * radius_m) {
    out << "room_size_m must exceed 4 radii\n";
  }
  const std::string s = out.str();
  if (!s.empty()) throw std::invalid_argument("sphere room scene: " + s);
}

std::vector<BodyDesc> sphere_room_bodies(const SphereRoomScene& scene) {
  scene.check();
  // Spheres on a jittered lattice of cells 2.5 r wide (so they never overlap), cells picked
  // at random from the lowest layers first.
  SplitMix64 rng(scene.seed);
  const double r = scene.radius_m;
  const double cell = 2.5 * r;
  const double half = 0.5 * scene.room_size_m;
  const auto per_axis = static_cast<long long>((scene.room_size_m - 2 * r) / cell);
  const auto layers = std::max(1LL, static_cast<long long>(per_axis * scene.fill_height_fraction));
  const long long capacity = per_axis * per_axis * layers;
  std::vector<BodyDesc> out;
  out.reserve(static_cast<std::size_t>(scene.bodies));
  std::unordered_map<long long, bool> used;
  while (static_cast<int>(out.size()) < scene.bodies) {
    const auto idx = static_cast<long long>(rng.uniform() * static_cast<double>(capacity));
    if (used[idx]) continue;
    used[idx] = true;
    const long long ix = idx % per_axis, iz = (idx / per_axis) % per_axis, iy = idx / (per_axis * per_axis);
    BodyDesc b;
    b.shape = Shape::kSphere;
    b.radius_m = r;
    b.mass_kg = 1.0;
    b.material = scene.material;
    const double jitter = 0.2 * r;
    b.position_m = {-half + r + cell * (static_cast<double>(ix) + 0.5) + rng.uniform(-jitter, jitter),
                    -half + r + cell * (static_cast<double>(iy) + 0.5) + rng.uniform(-jitter, jitter),
                    -half + r + cell * (static_cast<double>(iz) + 0.5) + rng.uniform(-jitter, jitter)};
    b.velocity_mps = {rng.uniform(-1, 1) * scene.max_speed_mps, rng.uniform(-1, 1) * scene.max_speed_mps,
                      rng.uniform(-1, 1) * scene.max_speed_mps};
    out.push_back(b);
  }
  return out;
}

World make_sphere_room(const SphereRoomScene& scene, PhysicsSettings settings) {
  settings.room_size_m = scene.room_size_m;
  World world(settings);
  for (const BodyDesc& b : sphere_room_bodies(scene)) world.add_body(b);
  return world;
}

void BoxRoomScene::check() const {
  room.check();
  std::ostringstream out;
  const Vec3& h = half_extents_m;
  const bool finite = std::isfinite(h.x) && std::isfinite(h.y) && std::isfinite(h.z);
  if (!(finite && h.x > 0 && h.y > 0 && h.z > 0)) {
    out << "half_extents_m must be finite and positive\n";
  } else if (length(h) > room.radius_m) {
    out << "a box's bounding radius |half_extents_m| = " << length(h) << " m exceeds the spheres' radius "
        << room.radius_m << " m (the bodies would start overlapping)\n";
  }
  if (box_every < 1) out << "box_every must be >= 1\n";
  const std::string s = out.str();
  if (!s.empty()) throw std::invalid_argument("box room scene: " + s);
}

std::vector<BodyDesc> box_room_bodies(const BoxRoomScene& scene) {
  scene.check();
  std::vector<BodyDesc> bodies = sphere_room_bodies(scene.room);
  const auto every = static_cast<std::size_t>(scene.box_every);
  for (std::size_t i = 0; i < bodies.size(); i += every) {
    BodyDesc& b = bodies[i];
    b.shape = Shape::kBox;
    b.half_extents_m = scene.half_extents_m;
    b.orientation = Quat::from_axis_angle({1.0, 0.5 + 0.1 * static_cast<double>(i % 7), 0.3},
                                          0.37 * static_cast<double>(i));
  }
  return bodies;
}

World make_box_room(const BoxRoomScene& scene, PhysicsSettings settings) {
  const std::vector<BodyDesc> bodies = box_room_bodies(scene);
  settings.room_size_m = scene.room.room_size_m;
  World world(settings);
  for (const BodyDesc& b : bodies) world.add_body(b);
  return world;
}

}  // namespace frameplan::sim::physics
