#include "frameplan/scene/layout.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <limits>
#include <tuple>
#include <vector>

#include <glm/common.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/trigonometric.hpp>

#include "frameplan/scene/features.h"

namespace frameplan::scene {
namespace {

constexpr float kPi = 3.14159265358979323846f;

// splitmix64: the same numbers on every platform and library (unlike <random>'s
// distributions).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  float uniform(float lo, float hi) {
    const double unit = static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0);
    return lo + static_cast<float>(unit) * (hi - lo);
  }

 private:
  std::uint64_t state_;
};

glm::vec3 to_vec3(const Vec3& v) {
  return glm::vec3(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
}

glm::vec3 clamp_into_room(glm::vec3 p, float half, float inset) {
  const float limit = std::max(half - inset, 0.0f);
  return glm::clamp(p, glm::vec3(-limit), glm::vec3(limit));
}

// The seeded palette: muted, distinct albedos.
glm::vec3 albedo_for(Rng& rng) {
  const float hue = rng.uniform(0.0f, 1.0f);
  const glm::vec3 k(0.0f, 2.0f / 3.0f, 1.0f / 3.0f);
  glm::vec3 c;
  for (int i = 0; i < 3; ++i) {
    const float t = std::fabs(std::fmod(hue + k[i], 1.0f) * 6.0f - 3.0f) - 1.0f;
    c[i] = std::clamp(t, 0.0f, 1.0f);
  }
  return glm::mix(glm::vec3(0.75f), c, 0.55f);
}

}  // namespace

SceneLayout::SceneLayout(const SceneSpec& spec)
    : aspect_(static_cast<float>(spec.width) / static_cast<float>(spec.height)),
      room_size_(static_cast<float>(spec.room_size)),
      object_radius_(static_cast<float>(kObjectRadiusShare) * static_cast<float>(spec.room_size)),
      light_range_(0.35f * static_cast<float>(spec.room_size)),
      camera_scripted_(!spec.camera.has_value()),
      fixed_camera_(spec.camera.value_or(CameraSpec{})) {
  const float half = 0.5f * room_size_;
  Rng rng(spec.seed * 0x2545f4914f6cdd1dull + 0x1234567ull);

  // Object 0 and the camera.
  const glm::vec3 diagonal = glm::normalize(glm::vec3(static_cast<float>(kCameraDiagonal[0]),
                                                     static_cast<float>(kCameraDiagonal[1]),
                                                     static_cast<float>(kCameraDiagonal[2])));
  const float distance =
      std::max(static_cast<float>(spec.caster_distance), 1.2f * object_radius_);
  if (spec.mesh_position) {
    mesh_position_ = clamp_into_room(to_vec3(*spec.mesh_position), half, object_radius_);
  } else {
    mesh_position_ = clamp_into_room(-diagonal * (0.5f * distance), half, object_radius_);
  }
  const glm::vec3 camera0 = clamp_into_room(mesh_position_ + diagonal * distance, half, 0.5f);
  camera_offset_ = camera0 - mesh_position_;

  // Copies on a grid in the plane facing the camera, nearest the centre first.
  const int n = spec.objects;
  const float spacing = static_cast<float>(object_grid_spacing(n, spec.room_size));
  const glm::vec3 forward = glm::normalize(-camera_offset_);
  const glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0.0f, 1.0f, 0.0f)));
  const glm::vec3 up = glm::cross(right, forward);
  const std::vector<std::pair<double, double>> cells = object_grid_offsets(n);
  objects_.reserve(static_cast<std::size_t>(std::max(n, 0)));
  for (int k = 0; k < n; ++k) {
    const auto [cx, cy] = cells[static_cast<std::size_t>(k)];
    const glm::vec2 cell = glm::vec2(static_cast<float>(cx), static_cast<float>(cy)) * spacing;
    ObjectPlacement o;
    o.position = clamp_into_room(mesh_position_ + right * cell.x + up * cell.y, half,
                                 object_radius_);
    o.yaw = rng.uniform(0.0f, 2.0f * kPi);
    o.albedo = albedo_for(rng);
    objects_.push_back(o);
  }

  // Lights: static first, then dynamic.
  const int lights = spec.lights();
  const float intensity = 1.3f / std::sqrt(static_cast<float>(std::max(lights, 1)));
  lights_.reserve(static_cast<std::size_t>(std::max(lights, 0)));
  for (int i = 0; i < lights; ++i) {
    LightPath path;
    const glm::vec3 seeded(rng.uniform(-0.4f, 0.4f) * room_size_,
                           rng.uniform(0.05f, 0.42f) * room_size_,
                           rng.uniform(-0.4f, 0.4f) * room_size_);
    path.base = i < static_cast<int>(spec.light_positions.size())
                    ? to_vec3(spec.light_positions[static_cast<std::size_t>(i)])
                    : seeded;
    path.color = intensity * glm::vec3(rng.uniform(0.8f, 1.0f), rng.uniform(0.8f, 1.0f),
                                       rng.uniform(0.8f, 1.0f));
    path.dynamic = i >= spec.static_lights;
    path.radius = 0.12f * room_size_;
    path.period_frames = rng.uniform(90.0f, 210.0f);
    path.phase = rng.uniform(0.0f, 2.0f * kPi);
    lights_.push_back(path);
  }
}

CameraPose SceneLayout::camera(std::int64_t frame) const {
  CameraPose c;
  if (camera_scripted_) {
    const float swing = glm::radians(15.0f) *
                        std::sin(2.0f * kPi * static_cast<float>(frame % kCameraSwingPeriodFrames) /
                                 static_cast<float>(kCameraSwingPeriodFrames));
    const glm::vec3 offset =
        glm::vec3(glm::rotate(glm::mat4(1.0f), swing, glm::vec3(0.0f, 1.0f, 0.0f)) *
                  glm::vec4(camera_offset_, 0.0f));
    c.position = clamp_into_room(mesh_position_ + offset, 0.5f * room_size_, 0.5f);
    c.target = mesh_position_;
    c.fov_deg = 60.0f;
  } else {
    c.position = to_vec3(fixed_camera_.position);
    c.target = to_vec3(fixed_camera_.target);
    c.fov_deg = static_cast<float>(fixed_camera_.fov_deg);
  }
  return c;
}

glm::vec3 SceneLayout::light_position(std::size_t light, std::int64_t frame) const {
  const LightPath& path = lights_.at(light);
  if (!path.dynamic) return path.base;
  const float a = path.phase + 2.0f * kPi *
                                   static_cast<float>(std::fmod(static_cast<double>(frame),
                                                                path.period_frames)) /
                                   path.period_frames;
  return clamp_into_room(
      path.base + path.radius * glm::vec3(std::cos(a), 0.3f * std::sin(2.0f * a), std::sin(a)),
      0.5f * room_size_, 1.0f);
}

namespace {

constexpr int kRaysAcross = 32;
constexpr int kRaysDown = 18;
constexpr int kFillFrames = 8;
constexpr double kNearPlane = 0.05;  // render/scene_script.cpp's camera

// Crossings of one view ray with the shadow volume of one sphere (centre p, radius r)
// lit from `light` (scene/layout.h: side crossings, the lit cap, the dark cap).
int volume_crossings(const glm::dvec3& eye, const glm::dvec3& d, const glm::dvec3& light,
                     const glm::dvec3& p, double r) {
  const glm::dvec3 to_centre = p - light;
  const double dist2 = glm::dot(to_centre, to_centre);
  if (dist2 <= r * r) return 0;  // the light inside the caster: no volume
  const double dist = std::sqrt(dist2);
  const glm::dvec3 a = to_centre / dist;
  const double cos2 = 1.0 - r * r / dist2;
  const double cos_half = std::sqrt(cos2);
  const double s0 = (dist2 - r * r) / dist;  // the tangent circle's distance along the axis
  int crossings = 0;
  // Lit cap: the ray meets the sphere in front of the camera.
  const glm::dvec3 oc = eye - p;
  const double b_s = glm::dot(oc, d);
  const double c_s = glm::dot(oc, oc) - r * r;
  const double disc_s = b_s * b_s - c_s;
  if (disc_s > 0 && -b_s + std::sqrt(disc_s) > kNearPlane) ++crossings;
  // Dark cap at infinity.
  const double da = glm::dot(d, a);
  if (da > cos_half) ++crossings;
  // Side: (s)^2 = cos2 |w + t d|^2 with s = (w + t d) . a > s0.
  const glm::dvec3 w = eye - light;
  const double wa = glm::dot(w, a);
  const double A = da * da - cos2;
  const double B = 2.0 * (wa * da - cos2 * glm::dot(w, d));
  const double C = wa * wa - cos2 * glm::dot(w, w);
  auto side = [&](double t) {
    if (!(t > kNearPlane)) return;
    if (wa + t * da >= s0) ++crossings;
  };
  if (std::fabs(A) < 1e-12) {
    if (std::fabs(B) > 1e-12) side(-C / B);
    return crossings;
  }
  const double disc = B * B - 4 * A * C;
  if (disc < 0) return crossings;
  const double root = std::sqrt(disc);
  side((-B - root) / (2 * A));
  side((-B + root) / (2 * A));
  return crossings;
}

// The screen length, in pixels, of the ray p + s d (s >= 0) under clip = m (x, 1): the
// ray's clip-space points are linear in s, so each of the planes -w <= x <= w,
// -w <= y <= w and w >= kMinW cuts the s interval once (Liang-Barsky), and the part left
// is a straight segment on the screen, ending at the vanishing point when the ray runs
// away from the camera for ever.
double screen_span(const glm::dmat4& m, const glm::dvec3& p, const glm::dvec3& d, double width,
                   double height) {
  constexpr double kMinW = 1e-6;
  const glm::dvec4 q0 = m * glm::dvec4(p, 1.0);
  const glm::dvec4 q1 = m * glm::dvec4(d, 0.0);
  double lo = 0, hi = std::numeric_limits<double>::infinity();
  // a0 + s a1 >= 0
  auto cut = [&](double a0, double a1) {
    if (std::fabs(a1) < 1e-15) {
      if (a0 < 0) hi = -1;
      return;
    }
    const double s = -a0 / a1;
    if (a1 > 0) lo = std::max(lo, s);
    else hi = std::min(hi, s);
  };
  cut(q0.w - kMinW, q1.w);
  cut(q0.w - q0.x, q1.w - q1.x);
  cut(q0.w + q0.x, q1.w + q1.x);
  cut(q0.w - q0.y, q1.w - q1.y);
  cut(q0.w + q0.y, q1.w + q1.y);
  if (!(hi > lo)) return 0;
  auto screen = [&](double s) {
    if (std::isinf(s)) return glm::dvec2(q1.x / q1.w, q1.y / q1.w);  // q1.w > 0 here
    const glm::dvec4 q = q0 + s * q1;
    return glm::dvec2(q.x / q.w, q.y / q.w);
  };
  const glm::dvec2 e = screen(hi) - screen(lo);
  return std::hypot(0.5 * e.x * width, 0.5 * e.y * height);
}

// What a sphere (centre c from the light, radius r) gets in the light's cube map
// (layout.h, VolumeCoverage::cube_faces and cube_texels).
struct CubeReach {
  int faces = 0;
  double texels = 0;
};

CubeReach cube_reach(const glm::dvec3& c, double r) {
  constexpr double kPiD = 3.14159265358979323846;
  const double whole = 6.0 * kCubeMapSize * kCubeMapSize;
  const double d2 = glm::dot(c, c);
  if (d2 <= r * r) return {6, whole};  // the light inside the caster
  CubeReach out;
  // Face +a's frustum: c_a >= |c_b| and c_a >= |c_c|; the sphere reaches it when it is
  // within r of all four side planes (conservative by a sliver at the frustum's edges).
  const double slack = r * std::sqrt(2.0);
  for (int axis = 0; axis < 3; ++axis) {
    const int b = (axis + 1) % 3, e = (axis + 2) % 3;
    for (double sign : {1.0, -1.0}) {
      const double along = sign * c[axis];
      if (along - std::fabs(c[b]) >= -slack && along - std::fabs(c[e]) >= -slack) ++out.faces;
    }
  }
  // The disc's texels: the solid angle times the density of the face its centre is in.
  const double solid = 2.0 * kPiD * (1.0 - std::sqrt(1.0 - r * r / d2));
  const glm::dvec3 a = glm::abs(c);
  const double major = std::max({a.x, a.y, a.z});
  const double q = (glm::dot(a, a) - major * major) / (major * major);  // u^2 + v^2
  const double half = 0.5 * kCubeMapSize;
  out.texels = std::min(whole, solid * half * half * std::pow(1.0 + q, 1.5));
  return out;
}

// The camera's frame: its eye, its unit forward, right and up axes, and the tangent of
// half its vertical field of view (the renderer's lookAt and perspective).
struct ViewBasis {
  glm::dvec3 eye{0.0}, forward{0, 0, 1}, right{1, 0, 0}, up{0, 1, 0};
  double tan_half = 1;
};

ViewBasis view_basis(const CameraPose& cam) {
  ViewBasis v;
  v.eye = glm::dvec3(cam.position);
  glm::dvec3 forward = glm::dvec3(cam.target) - v.eye;
  if (!(glm::length(forward) > 1e-6)) forward = glm::dvec3(0, 0, 1);
  v.forward = glm::normalize(forward);
  glm::dvec3 up(0, 1, 0);
  if (glm::length(glm::cross(v.forward, up)) < 1e-4) up = glm::dvec3(0, 0, 1);
  v.right = glm::normalize(glm::cross(v.forward, up));
  v.up = glm::cross(v.right, v.forward);
  v.tan_half = std::tan(glm::radians(static_cast<double>(cam.fov_deg)) / 2);
  return v;
}

// Every `stride`-th caster of the layout, at most `most` of them, evenly over the list
// (nearest the grid's centre first), and the weight that scales their sum to all of them.
struct CasterSample {
  std::vector<glm::dvec3> centres;
  double weight = 1;
};

CasterSample sample_casters(const SceneLayout& layout, std::size_t most) {
  CasterSample s;
  const std::vector<ObjectPlacement>& all = layout.objects();
  const std::size_t n = all.size(), m = std::min(n, most);
  s.centres.reserve(m);
  for (std::size_t k = 0; k < m; ++k) s.centres.emplace_back(all[k * n / m].position);
  s.weight = m > 0 ? static_cast<double>(n) / static_cast<double>(m) : 0.0;
  return s;
}

}  // namespace

VolumeCoverage volume_coverage(const SceneLayout& layout, std::size_t light, int width_px,
                               int height_px, std::size_t fill_casters) {
  VolumeCoverage out;
  const double width = width_px, height = height_px;
  const double r = layout.object_radius();
  const CasterSample filled = sample_casters(layout, std::max<std::size_t>(fill_casters, 1));
  const CasterSample spanned = sample_casters(layout, kVolumeSpanCastObjects);
  for (int f = 0; f < kFillFrames; ++f) {
    const std::int64_t frame = static_cast<std::int64_t>(f) * kCameraSwingPeriodFrames / kFillFrames;
    const ViewBasis basis = view_basis(layout.camera(frame));
    const glm::dvec3 &eye = basis.eye, &forward = basis.forward, &right = basis.right;
    const glm::dvec3& up = basis.up;
    const double tan_half = basis.tan_half;
    const double aspect = layout.aspect();
    const glm::dvec3 lp(layout.light_position(light, frame));
    for (int j = 0; j < kRaysDown; ++j) {
      const double v = (1.0 - 2.0 * (j + 0.5) / kRaysDown) * tan_half;
      for (int i = 0; i < kRaysAcross; ++i) {
        const double u = (2.0 * (i + 0.5) / kRaysAcross - 1.0) * tan_half * aspect;
        const glm::dvec3 d = glm::normalize(forward + u * right + v * up);
        for (const glm::dvec3& c : filled.centres) {
          out.fill += filled.weight * volume_crossings(eye, d, lp, c, r);
        }
      }
    }
    // The extrusions' span: view and projection as the renderer's (the camera's matrices).
    glm::dmat4 view(1.0);
    view[0] = glm::dvec4(right.x, up.x, -forward.x, 0);
    view[1] = glm::dvec4(right.y, up.y, -forward.y, 0);
    view[2] = glm::dvec4(right.z, up.z, -forward.z, 0);
    view[3] = glm::dvec4(-glm::dot(right, eye), -glm::dot(up, eye), glm::dot(forward, eye), 1);
    glm::dmat4 proj(0.0);
    proj[0][0] = 1.0 / (aspect * tan_half);
    proj[1][1] = 1.0 / tan_half;
    proj[2][3] = -1.0;  // w = -z_view: only x, y and w matter here
    const glm::dmat4 m = proj * view;
    for (const glm::dvec3& p : spanned.centres) {
      const glm::dvec3 away = p - lp;
      const double len = glm::length(away);
      const CubeReach reach = cube_reach(away, r);
      out.cube_faces += spanned.weight * reach.faces;
      out.cube_texels += spanned.weight * reach.texels;
      if (len <= r) continue;
      out.span_px += spanned.weight * screen_span(m, p, away / len, width, height);
    }
  }
  out.fill /= static_cast<double>(kFillFrames) * kRaysAcross * kRaysDown;
  out.span_px /= kFillFrames;
  out.cube_faces /= kFillFrames;
  out.cube_texels /= kFillFrames;
  return out;
}

namespace {

// Everything the layout's first lights read, except how many lights follow them
// (layout.h: light i's path does not depend on that).
using FillKey = std::tuple<std::uint64_t, int, int, double, double, int, int, std::vector<double>>;

// Object 0's place and the fixed camera, when the spec gives them, tagged so that neither
// can pass for the other.
void append_placement(const SceneSpec& spec, std::vector<double>& placed) {
  if (spec.mesh_position) {
    placed.push_back(1);
    placed.insert(placed.end(), spec.mesh_position->begin(), spec.mesh_position->end());
  }
  if (spec.camera) {
    placed.push_back(2);
    placed.insert(placed.end(), spec.camera->position.begin(), spec.camera->position.end());
    placed.insert(placed.end(), spec.camera->target.begin(), spec.camera->target.end());
    placed.push_back(spec.camera->fov_deg);
  }
}

FillKey fill_key(const SceneSpec& spec) {
  std::vector<double> placed;
  for (const Vec3& v : spec.light_positions) placed.insert(placed.end(), v.begin(), v.end());
  append_placement(spec, placed);
  return {spec.seed, spec.objects, spec.static_lights, spec.room_size, spec.caster_distance,
          spec.width, spec.height, std::move(placed)};
}

constexpr std::size_t kFillMemoLimit = 4096;

}  // namespace

std::vector<VolumeCoverage> volume_coverage_per_light(const SceneSpec& spec) {
  const int lights = spec.lights();
  if (lights <= 0) return {};
  if (spec.objects <= 0) return std::vector<VolumeCoverage>(static_cast<std::size_t>(lights));
  const int placed = static_cast<int>(
      std::min<std::size_t>(spec.light_positions.size(), static_cast<std::size_t>(lights)));
  const std::size_t exact =
      static_cast<std::size_t>(std::min(lights, placed + kVolumeFillExactLights));

  static std::mutex mutex;
  static std::map<FillKey, std::vector<VolumeCoverage>> memo;  // the first lights'
  FillKey key = fill_key(spec);
  std::vector<VolumeCoverage> cast;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (auto it = memo.find(key); it != memo.end()) cast = it->second;
  }
  if (cast.size() < exact) {
    const SceneLayout layout(spec);
    for (std::size_t i = cast.size(); i < exact; ++i) {
      cast.push_back(volume_coverage(layout, i, spec.width, spec.height));
    }
    std::lock_guard<std::mutex> lock(mutex);
    if (memo.size() >= kFillMemoLimit) memo.clear();
    std::vector<VolumeCoverage>& kept = memo[std::move(key)];
    if (kept.size() < cast.size()) kept = cast;
  }
  std::vector<VolumeCoverage> out(cast.begin(), cast.begin() + static_cast<std::ptrdiff_t>(exact));
  VolumeCoverage mean;
  const std::size_t seeded = exact - static_cast<std::size_t>(placed);
  for (std::size_t i = static_cast<std::size_t>(placed); i < exact; ++i) {
    mean.fill += out[i].fill / static_cast<double>(seeded);
    mean.span_px += out[i].span_px / static_cast<double>(seeded);
    mean.cube_faces += out[i].cube_faces / static_cast<double>(seeded);
    mean.cube_texels += out[i].cube_texels / static_cast<double>(seeded);
  }
  out.resize(static_cast<std::size_t>(lights), mean);
  return out;
}

namespace {

// The share of a sphere's surface between two parallel planes, at signed distances h1 and
// h2 from its centre (positive towards the space between them): a cap of height t holds
// t / 2r of the surface (Archimedes), so each plane leaves (1 + h / r) / 2 of it inside.
double share_between(double h1, double h2, double r) {
  auto inside = [r](double h) { return std::clamp(0.5 * (1.0 + h / r), 0.0, 1.0); };
  return std::max(0.0, inside(h1) + inside(h2) - 1.0);
}

}  // namespace

ViewCoverage view_coverage(const SceneLayout& layout, std::size_t cast_objects) {
  ViewCoverage out;
  const CasterSample cast = sample_casters(layout, std::max<std::size_t>(cast_objects, 1));
  const double r = layout.object_radius();
  const double aspect = layout.aspect();
  const int frames = layout.camera_scripted() ? kFillFrames : 1;
  constexpr int kRays = kViewRaysAcross * kViewRaysDown;
  std::vector<glm::dvec3> rays(kRays);
  double hits = 0;
  for (int f = 0; f < frames; ++f) {
    const std::int64_t frame = static_cast<std::int64_t>(f) * kCameraSwingPeriodFrames / frames;
    const ViewBasis view = view_basis(layout.camera(frame));
    const double half_h = view.tan_half, half_w = view.tan_half * aspect;
    // Ray (i, j) runs through the centre of cell (i, j) of the image plane at unit distance.
    for (int j = 0; j < kViewRaysDown; ++j) {
      const double v = (1.0 - 2.0 * (j + 0.5) / kViewRaysDown) * half_h;
      for (int i = 0; i < kViewRaysAcross; ++i) {
        const double u = (2.0 * (i + 0.5) / kViewRaysAcross - 1.0) * half_w;
        rays[static_cast<std::size_t>(j * kViewRaysAcross + i)] =
            glm::normalize(view.forward + u * view.right + v * view.up);
      }
    }
    const double across_cos = 1.0 / std::sqrt(1.0 + half_w * half_w);  // cos atan(half_w)
    const double down_cos = 1.0 / std::sqrt(1.0 + half_h * half_h);
    for (const glm::dvec3& c : cast.centres) {
      const glm::dvec3 p = c - view.eye;
      const double x = glm::dot(p, view.right), y = glm::dot(p, view.up);
      const double z = glm::dot(p, view.forward);
      if (z <= -r) continue;  // behind the eye
      // The share of its surface, and so of its triangles, between the view's side planes,
      // each at distance (z tan - x) cos from the centre.
      const double share = share_between((z * half_w - x) * across_cos,
                                         (z * half_w + x) * across_cos, r) *
                           share_between((z * half_h - y) * down_cos,
                                         (z * half_h + y) * down_cos, r);
      if (!(share > 0)) continue;
      out.in_view += cast.weight * share;
      int i0 = 0, i1 = kViewRaysAcross - 1, j0 = 0, j1 = kViewRaysDown - 1;
      if (z > r) {  // only the rays through the image of the sphere's bounding box
        const double u_lo = std::min((x - r) / (z - r), (x - r) / (z + r));
        const double u_hi = std::max((x + r) / (z - r), (x + r) / (z + r));
        const double v_lo = std::min((y - r) / (z - r), (y - r) / (z + r));
        const double v_hi = std::max((y + r) / (z - r), (y + r) / (z + r));
        auto index = [](double a, int n) {  // the (fractional) ray index at a in [-1, 1]
          return std::clamp((a + 1.0) * 0.5 * n - 0.5, -1.0, static_cast<double>(n));
        };
        i0 = std::max(0, static_cast<int>(std::ceil(index(u_lo / half_w, kViewRaysAcross))));
        i1 = std::min(kViewRaysAcross - 1,
                      static_cast<int>(std::floor(index(u_hi / half_w, kViewRaysAcross))));
        j0 = std::max(0, static_cast<int>(std::ceil(index(-v_hi / half_h, kViewRaysDown))));
        j1 = std::min(kViewRaysDown - 1,
                      static_cast<int>(std::floor(index(-v_lo / half_h, kViewRaysDown))));
      }
      const double p2 = glm::dot(p, p);
      for (int j = j0; j <= j1; ++j) {
        for (int i = i0; i <= i1; ++i) {
          const std::size_t k = static_cast<std::size_t>(j * kViewRaysAcross + i);
          const double t = glm::dot(p, rays[k]);
          const double miss2 = p2 - t * t;  // the ray's squared distance from the centre
          if (miss2 < r * r && t + std::sqrt(r * r - miss2) > kNearPlane) hits += cast.weight;
        }
      }
    }
  }
  const double per_ray = 1.0 / (static_cast<double>(frames) * kRays);
  out.in_view /= frames;
  out.sphere_screens = hits * per_ray;
  return out;
}

namespace {

// What the objects' places and the camera depend on (not the lights, nor the mesh: every
// mesh is fitted to the same bounding sphere).
using ViewKey = std::tuple<std::uint64_t, int, double, double, int, int, std::vector<double>>;

ViewKey view_key(const SceneSpec& spec) {
  std::vector<double> placed;
  append_placement(spec, placed);
  return {spec.seed, spec.objects, spec.room_size, spec.caster_distance, spec.width,
          spec.height, std::move(placed)};
}

}  // namespace

ViewCoverage view_coverage_of(const SceneSpec& spec) {
  if (spec.objects <= 0 || spec.width <= 0 || spec.height <= 0) return {};
  static std::mutex mutex;
  static std::map<ViewKey, ViewCoverage> memo;
  ViewKey key = view_key(spec);
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (auto it = memo.find(key); it != memo.end()) return it->second;
  }
  ViewCoverage view = view_coverage(SceneLayout(spec));
  std::lock_guard<std::mutex> lock(mutex);
  if (memo.size() >= kFillMemoLimit) memo.clear();
  memo.emplace(std::move(key), view);
  return view;
}

}  // namespace frameplan::scene
