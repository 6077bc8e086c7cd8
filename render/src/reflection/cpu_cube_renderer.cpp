// The CPU cube map renderer (reflection.medium): see cpu_cube_renderer.h for the
// conventions. Three phases per render, each spread over the worker pool:
//   1. vertices: world position and per-vertex lighting (by object; the room is item 0),
//   2. setup: per face, object culling, clipping, projection to fixed point (by face),
//   3. raster: per (face, band of rows), edge functions and the depth test.
#include "frameplan/render/reflection/cpu_cube_renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>

namespace frameplan::render {
namespace {

using cpu_cube_detail::ClipVertex;

constexpr int kSubpixelBits = 8;
constexpr std::int64_t kSubpixel = 1 << kSubpixelBits;  // fixed-point units per texel
constexpr int kMaxBands = 8;

// Rows of the face's view: sc, tc and w (the distance along the major axis) as dot
// products with r = p - centre (the GL table in the header).
struct FaceAxes {
  glm::vec3 s;
  glm::vec3 t;
  glm::vec3 w;
};
constexpr std::array<FaceAxes, 6> kFaces = {{
    {{0, 0, -1}, {0, -1, 0}, {1, 0, 0}},   // +X: sc = -rz, tc = -ry, ma = rx
    {{0, 0, 1}, {0, -1, 0}, {-1, 0, 0}},   // -X: sc = +rz, tc = -ry, ma = -rx
    {{1, 0, 0}, {0, 0, 1}, {0, 1, 0}},     // +Y: sc = +rx, tc = +rz, ma = ry
    {{1, 0, 0}, {0, 0, -1}, {0, -1, 0}},   // -Y: sc = +rx, tc = -rz, ma = -ry
    {{1, 0, 0}, {0, -1, 0}, {0, 0, 1}},    // +Z: sc = +rx, tc = -ry, ma = rz
    {{-1, 0, 0}, {0, -1, 0}, {0, 0, -1}},  // -Z: sc = -rx, tc = -ry, ma = -rz
}};

// Signed distances to the five clip planes (>= 0 inside).
inline float plane_distance(const ClipVertex& v, int plane) {
  switch (plane) {
    case 0: return v.w - CpuCubeRenderer::kNearPlane;
    case 1: return v.w - v.x;
    case 2: return v.w + v.x;
    case 3: return v.w - v.y;
    default: return v.w + v.y;
  }
}

inline ClipVertex lerp(const ClipVertex& a, const ClipVertex& b, float t) {
  return {a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t, a.w + (b.w - a.w) * t,
          a.color + (b.color - a.color) * t};
}

// Sutherland-Hodgman against the five planes; `poly` holds up to 8 vertices (3 + 5).
int clip_polygon(std::array<ClipVertex, 8>& poly, int count) {
  std::array<ClipVertex, 8> out;
  for (int plane = 0; plane < 5 && count > 0; ++plane) {
    int n = 0;
    for (int i = 0; i < count; ++i) {
      const ClipVertex& a = poly[i];
      const ClipVertex& b = poly[(i + 1) % count];
      const float da = plane_distance(a, plane);
      const float db = plane_distance(b, plane);
      if (da >= 0) out[n++] = a;
      // From the inside vertex to the outside one, so the two triangles sharing an edge
      // compute the same crossing point bit for bit.
      if (da >= 0 && db < 0) out[n++] = lerp(a, b, da / (da - db));
      if (da < 0 && db >= 0) out[n++] = lerp(b, a, db / (db - da));
    }
    count = n;
    std::copy(out.begin(), out.begin() + n, poly.begin());
  }
  return count;
}

inline std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}
inline std::int64_t ceil_div(std::int64_t a, std::int64_t b) { return -floor_div(-a, b); }

inline std::uint8_t to_byte(float c) {
  const float clamped = std::clamp(c, 0.0f, 1.0f);
  return static_cast<std::uint8_t>(clamped * 255.0f + 0.5f);
}

glm::vec3 lit_color(glm::vec3 position, glm::vec3 normal, glm::vec3 albedo, glm::vec3 centre,
                    const CpuCubeScene& scene) {
  // Two-sided: the side facing the cube's centre is the visible one.
  if (glm::dot(normal, centre - position) < 0) normal = -normal;
  glm::vec3 color = albedo * scene.ambient;
  for (const PointLight& light : scene.lights) {
    const glm::vec3 to_light = light.position - position;
    const float d = glm::length(to_light);
    const glm::vec3 l = to_light / std::max(d, 1e-4f);
    const float ndl = std::max(glm::dot(normal, l), 0.0f);
    if (ndl <= 0) continue;
    const float q = d / light.range;
    const float attenuation = 1.0f / (1.0f + q * q);
    color += light.color * (attenuation * ndl) * albedo;
  }
  return color;
}

Mesh make_unit_room(int subdivisions) {
  Mesh room;
  room.name = "cpu_cube_room";
  struct Wall {
    glm::vec3 normal, a, b;  // inward normal, in-plane axes
  };
  const Wall walls[6] = {
      {{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
      {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}, {{0, 1, 0}, {1, 0, 0}, {0, 0, 1}},
      {{0, 0, -1}, {1, 0, 0}, {0, 1, 0}}, {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},
  };
  const int k = subdivisions;
  for (const Wall& wall : walls) {
    const auto base = static_cast<std::uint32_t>(room.positions.size());
    const glm::vec3 plane_centre = -wall.normal * 0.5f;
    for (int j = 0; j <= k; ++j) {
      for (int i = 0; i <= k; ++i) {
        const float u = static_cast<float>(i) / static_cast<float>(k) - 0.5f;
        const float v = static_cast<float>(j) / static_cast<float>(k) - 0.5f;
        room.positions.push_back(plane_centre + wall.a * u + wall.b * v);
        room.normals.push_back(wall.normal);
      }
    }
    const auto stride = static_cast<std::uint32_t>(k + 1);
    for (std::uint32_t j = 0; j < static_cast<std::uint32_t>(k); ++j) {
      for (std::uint32_t i = 0; i < static_cast<std::uint32_t>(k); ++i) {
        const std::uint32_t v00 = base + j * stride + i;
        room.triangles.push_back({v00, v00 + 1, v00 + stride + 1});
        room.triangles.push_back({v00, v00 + stride + 1, v00 + stride});
      }
    }
  }
  return room;
}

template <typename F>
void call(void* context, int item) {
  (*static_cast<F*>(context))(item);
}

}  // namespace

void CpuCubeSettings::validate() const {
  if (face_size < 1 || face_size > 4096) {
    throw std::invalid_argument("CpuCubeSettings.face_size: expected a whole number in [1, 4096], got " +
                                std::to_string(face_size));
  }
  if (threads < 1 || threads > 64) {
    throw std::invalid_argument("CpuCubeSettings.threads: expected a whole number in [1, 64], got " +
                                std::to_string(threads));
  }
}

CpuCubeRenderer::CpuCubeRenderer(const CpuCubeSettings& settings) : settings_(settings) {
  settings_.validate();
  const int n = settings_.face_size;
  bands_ = std::min(n, kMaxBands);
  rows_per_band_ = (n + bands_ - 1) / bands_;
  bands_ = (n + rows_per_band_ - 1) / rows_per_band_;
  room_unit_ = make_unit_room(kRoomWallSubdivisions);
  depth_.assign(static_cast<std::size_t>(6) * static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0.0f);
  face_triangles_.resize(6);
  face_setup_triangles_.fill(0);
  item_fragments_.assign(static_cast<std::size_t>(6 * bands_), 0);
  vertices_.resize(room_unit_.positions.size());
  for (int i = 1; i < settings_.threads; ++i) workers_.emplace_back([this] { worker_loop(); });
}

CpuCubeRenderer::~CpuCubeRenderer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  work_ready_.notify_all();
  for (std::thread& worker : workers_) worker.join();
}

std::size_t CpuCubeRenderer::output_bytes() const {
  const auto n = static_cast<std::size_t>(settings_.face_size);
  return 6 * n * n * 4;
}

void CpuCubeRenderer::worker_loop() {
  std::uint64_t seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    work_ready_.wait(lock, [&] { return stopping_ || generation_ != seen; });
    if (stopping_) return;
    seen = generation_;
    while (next_item_ < work_items_) {
      const int item = next_item_++;
      WorkFn fn = work_fn_;
      void* context = work_context_;
      lock.unlock();
      fn(context, item);
      lock.lock();
      if (++items_done_ == work_items_) work_done_.notify_all();
    }
  }
}

void CpuCubeRenderer::run_parallel(int items, WorkFn fn, void* context) {
  if (workers_.empty()) {
    for (int i = 0; i < items; ++i) fn(context, i);
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  work_fn_ = fn;
  work_context_ = context;
  work_items_ = items;
  next_item_ = 0;
  items_done_ = 0;
  ++generation_;
  work_ready_.notify_all();
  while (next_item_ < work_items_) {
    const int item = next_item_++;
    lock.unlock();
    fn(context, item);
    lock.lock();
    ++items_done_;
  }
  work_done_.wait(lock, [&] { return items_done_ == work_items_; });
  work_fn_ = nullptr;
  work_context_ = nullptr;
}

void CpuCubeRenderer::light_vertices(const CpuCubeScene& scene, glm::vec3 centre, int item) {
  if (item == 0) {
    for (std::size_t v = 0; v < room_unit_.positions.size(); ++v) {
      const glm::vec3 p = room_unit_.positions[v] * scene.room_size;
      vertices_[v] = {p, lit_color(p, room_unit_.normals[v], kRoomAlbedo, centre, scene)};
    }
    return;
  }
  const auto k = static_cast<std::size_t>(item - 1);
  const ObjectInstance& object = scene.objects[k];
  const glm::mat4& m = object.world_from_object;
  const glm::mat3 normal_from_object = glm::transpose(glm::inverse(glm::mat3(m)));
  const Mesh& mesh = *scene.mesh;
  WorldVertex* out = vertices_.data() + vertex_base_[k];
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const glm::vec3 p = glm::vec3(m * glm::vec4(mesh.positions[v], 1.0f));
    glm::vec3 normal = normal_from_object * mesh.normals[v];
    const float length = glm::length(normal);
    normal = length > 0 ? normal / length : glm::vec3(0, 1, 0);
    out[v] = {p, lit_color(p, normal, object.albedo, centre, scene)};
  }
}

void CpuCubeRenderer::setup_face(const CpuCubeScene& scene, glm::vec3 centre, int face) {
  const FaceAxes& axes = kFaces[static_cast<std::size_t>(face)];
  const float n = static_cast<float>(settings_.face_size);
  const auto last = static_cast<std::int64_t>(settings_.face_size - 1);
  std::vector<ScreenTriangle>& list = face_triangles_[static_cast<std::size_t>(face)];
  list.clear();

  // Frustum planes in r-space for culling spheres: near, and w -+ s, w -+ t (normalised).
  const glm::vec3 side_normals[4] = {
      glm::normalize(axes.w - axes.s), glm::normalize(axes.w + axes.s),
      glm::normalize(axes.w - axes.t), glm::normalize(axes.w + axes.t)};
  auto sphere_visible = [&](const ObjectSphere& sphere) {
    const glm::vec3 r = sphere.centre - centre;
    if (glm::dot(axes.w, r) - kNearPlane < -sphere.radius) return false;
    for (const glm::vec3& plane : side_normals) {
      if (glm::dot(plane, r) < -sphere.radius) return false;
    }
    return true;
  };

  auto to_clip = [&](const WorldVertex& v) {
    const glm::vec3 r = v.position - centre;
    return ClipVertex{glm::dot(axes.s, r), glm::dot(axes.t, r), glm::dot(axes.w, r), v.color};
  };
  // Projection to fixed point; the one formula for projected vertices and clip results, so
  // an edge shared by a clipped and an unclipped triangle snaps to the same points.
  auto project = [&](const ClipVertex& v) {
    ProjectedVertex out;
    const float inv_w = 1.0f / v.w;
    const float px = (v.x * inv_w + 1.0f) * 0.5f * n;
    const float py = (v.y * inv_w + 1.0f) * 0.5f * n;
    out.x = static_cast<std::int32_t>(std::lround(px * static_cast<float>(kSubpixel)));
    out.y = static_cast<std::int32_t>(std::lround(py * static_cast<float>(kSubpixel)));
    out.inv_w = inv_w;
    out.color_over_w = v.color * inv_w;
    return out;
  };

  std::int64_t set_up = 0;
  auto emit = [&](const ProjectedVertex& a, const ProjectedVertex& b, const ProjectedVertex& c) {
    ++set_up;
    const std::int64_t area = static_cast<std::int64_t>(b.x - a.x) * (c.y - a.y) -
                              static_cast<std::int64_t>(b.y - a.y) * (c.x - a.x);
    if (area == 0) return;
    const std::int64_t half = kSubpixel / 2;  // texel centres at i * 256 + 128
    const std::int64_t min_x = std::min({a.x, b.x, c.x});
    const std::int64_t max_x = std::max({a.x, b.x, c.x});
    const std::int64_t min_y = std::min({a.y, b.y, c.y});
    const std::int64_t max_y = std::max({a.y, b.y, c.y});
    const std::int64_t c0 = std::max<std::int64_t>(0, ceil_div(min_x - half, kSubpixel));
    const std::int64_t c1 = std::min(last, floor_div(max_x - half, kSubpixel));
    const std::int64_t r0 = std::max<std::int64_t>(0, ceil_div(min_y - half, kSubpixel));
    const std::int64_t r1 = std::min(last, floor_div(max_y - half, kSubpixel));
    if (c0 > c1 || r0 > r1) return;  // covers no texel centre
    // Positive winding (no culling: the room is seen from inside).
    const ProjectedVertex* vs[3] = {&a, area > 0 ? &b : &c, area > 0 ? &c : &b};
    ScreenTriangle tri;
    for (int i = 0; i < 3; ++i) {
      tri.x[i] = vs[i]->x;
      tri.y[i] = vs[i]->y;
      tri.inv_w[i] = vs[i]->inv_w;
      tri.color_over_w[i] = vs[i]->color_over_w;
    }
    tri.col_min = static_cast<std::int32_t>(c0);
    tri.col_max = static_cast<std::int32_t>(c1);
    tri.row_min = static_cast<std::int32_t>(r0);
    tri.row_max = static_cast<std::int32_t>(r1);
    list.push_back(tri);
  };

  // Per vertex of one mesh instance: clip coordinates, the planes it is outside of
  // (bit p: plane p), and its projection when it is inside them all.
  std::vector<FaceVertex>& scratch = face_scratch_[static_cast<std::size_t>(face)];
  auto draw = [&](const WorldVertex* vertices, std::size_t count,
                  const std::vector<std::array<std::uint32_t, 3>>& triangles) {
    for (std::size_t v = 0; v < count; ++v) {
      FaceVertex& fv = scratch[v];
      fv.clip = to_clip(vertices[v]);
      fv.outside = 0;
      for (int plane = 0; plane < 5; ++plane) {
        if (plane_distance(fv.clip, plane) < 0) fv.outside |= static_cast<std::uint8_t>(1u << plane);
      }
      if (fv.outside == 0) fv.projected = project(fv.clip);
    }
    for (const auto& t : triangles) {
      const FaceVertex& a = scratch[t[0]];
      const FaceVertex& b = scratch[t[1]];
      const FaceVertex& c = scratch[t[2]];
      if ((a.outside & b.outside & c.outside) != 0) continue;  // wholly outside one plane
      if ((a.outside | b.outside | c.outside) == 0) {
        emit(a.projected, b.projected, c.projected);
        continue;
      }
      std::array<ClipVertex, 8> poly{a.clip, b.clip, c.clip};
      const int vertices_left = clip_polygon(poly, 3);
      if (vertices_left < 3) continue;
      std::array<ProjectedVertex, 8> projected;
      for (int i = 0; i < vertices_left; ++i) projected[static_cast<std::size_t>(i)] = project(poly[static_cast<std::size_t>(i)]);
      for (int i = 1; i + 1 < vertices_left; ++i) {
        emit(projected[0], projected[static_cast<std::size_t>(i)], projected[static_cast<std::size_t>(i + 1)]);
      }
    }
  };

  draw(vertices_.data(), room_unit_.positions.size(), room_unit_.triangles);
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    if (!sphere_visible(spheres_[k])) continue;
    draw(vertices_.data() + vertex_base_[k], scene.mesh->positions.size(), scene.mesh->triangles);
  }
  face_setup_triangles_[static_cast<std::size_t>(face)] = set_up;
}

void CpuCubeRenderer::raster_band(int face, int band, std::span<std::uint8_t> rgba_out) {
  const int n = settings_.face_size;
  const int row_begin = band * rows_per_band_;
  const int row_end = std::min(n, row_begin + rows_per_band_);
  const std::size_t face_offset = static_cast<std::size_t>(face) * static_cast<std::size_t>(n) * n;
  float* depth = depth_.data() + face_offset;
  std::uint8_t* color = rgba_out.data() + face_offset * 4;

  for (int row = row_begin; row < row_end; ++row) {
    const std::size_t offset = static_cast<std::size_t>(row) * n;
    std::fill(depth + offset, depth + offset + n, 0.0f);
    for (int i = 0; i < n; ++i) {
      std::uint8_t* px = color + (offset + i) * 4;
      px[0] = px[1] = px[2] = 0;
      px[3] = 255;
    }
  }

  std::int64_t fragments = 0;
  for (const ScreenTriangle& tri : face_triangles_[static_cast<std::size_t>(face)]) {
    const int r0 = std::max(tri.row_min, row_begin);
    const int r1 = std::min(tri.row_max, row_end - 1);
    if (r0 > r1) continue;
    // Edge e runs from vertex e to e + 1 and weighs the opposite vertex e + 2.
    std::int64_t dx[3], dy[3], start[3], bias[3];
    const std::int64_t px0 = static_cast<std::int64_t>(tri.col_min) * kSubpixel + kSubpixel / 2;
    const std::int64_t py0 = static_cast<std::int64_t>(r0) * kSubpixel + kSubpixel / 2;
    for (int e = 0; e < 3; ++e) {
      const int a = e, b = (e + 1) % 3;
      dx[e] = tri.x[b] - tri.x[a];
      dy[e] = tri.y[b] - tri.y[a];
      start[e] = dx[e] * (py0 - tri.y[a]) - dy[e] * (px0 - tri.x[a]);
      // Fill rule: a texel centre exactly on an edge belongs to one side only. The two
      // triangles sharing an edge run it in opposite directions, so exactly one of them
      // satisfies this test.
      bias[e] = (dy[e] > 0 || (dy[e] == 0 && dx[e] < 0)) ? 0 : -1;
    }
    const std::int64_t area = dx[0] * (tri.y[2] - tri.y[0]) - dy[0] * (tri.x[2] - tri.x[0]);
    const float inv_area = static_cast<float>(1.0 / static_cast<double>(area));
    for (int row = r0; row <= r1; ++row) {
      const std::int64_t step_rows = static_cast<std::int64_t>(row - r0) * kSubpixel;
      std::int64_t edge[3];
      for (int e = 0; e < 3; ++e) edge[e] = start[e] + dx[e] * step_rows;
      const std::size_t row_offset = static_cast<std::size_t>(row) * n;
      for (int col = tri.col_min; col <= tri.col_max; ++col) {
        if (edge[0] + bias[0] >= 0 && edge[1] + bias[1] >= 0 && edge[2] + bias[2] >= 0) {
          // Weights: vertex 2 by edge 0, vertex 0 by edge 1, vertex 1 by edge 2.
          const float l2 = static_cast<float>(edge[0]) * inv_area;
          const float l0 = static_cast<float>(edge[1]) * inv_area;
          const float l1 = 1.0f - l0 - l2;
          const float inv_w = l0 * tri.inv_w[0] + l1 * tri.inv_w[1] + l2 * tri.inv_w[2];
          float& stored = depth[row_offset + col];
          if (inv_w > stored) {
            stored = inv_w;
            const glm::vec3 c = (tri.color_over_w[0] * l0 + tri.color_over_w[1] * l1 +
                                 tri.color_over_w[2] * l2) / inv_w;
            std::uint8_t* px = color + (row_offset + col) * 4;
            px[0] = to_byte(c.r);
            px[1] = to_byte(c.g);
            px[2] = to_byte(c.b);
            ++fragments;
          }
        }
        for (int e = 0; e < 3; ++e) edge[e] -= dy[e] * kSubpixel;
      }
    }
  }
  item_fragments_[static_cast<std::size_t>(face * bands_ + band)] = fragments;
}

void CpuCubeRenderer::render(const CpuCubeScene& scene, glm::vec3 centre, std::span<std::uint8_t> rgba_out) {
  if (rgba_out.size() != output_bytes()) {
    throw std::invalid_argument("CpuCubeRenderer::render: rgba_out holds " + std::to_string(rgba_out.size()) +
                                " bytes, expected 6 * face_size^2 * 4 = " + std::to_string(output_bytes()));
  }
  if (!scene.objects.empty() && scene.mesh == nullptr) {
    throw std::invalid_argument("CpuCubeRenderer::render: scene has objects but no mesh");
  }
  if (!(scene.room_size > 0) || !std::isfinite(scene.room_size)) {
    throw std::invalid_argument("CpuCubeRenderer::render: room_size must be positive and finite, got " +
                                std::to_string(scene.room_size));
  }

  // Buffers sized for this scene (they grow only when a scene is larger than any before).
  const std::size_t objects = scene.objects.size();
  const std::size_t mesh_vertices = scene.mesh ? scene.mesh->positions.size() : 0;
  const std::size_t total = room_unit_.positions.size() + objects * mesh_vertices;
  if (vertices_.size() < total) vertices_.resize(total);
  if (vertex_base_.size() < objects) vertex_base_.resize(objects);
  if (spheres_.size() < objects) spheres_.resize(objects);
  const std::size_t scratch = std::max(room_unit_.positions.size(), mesh_vertices);
  for (auto& f : face_scratch_) {
    if (f.size() < scratch) f.resize(scratch);
  }
  glm::vec3 mesh_centre{0.0f};
  float mesh_radius = 0;
  if (scene.mesh && objects > 0) {
    mesh_centre = bounds(*scene.mesh).centre();
    for (const glm::vec3& p : scene.mesh->positions) mesh_radius = std::max(mesh_radius, glm::length(p - mesh_centre));
  }
  for (std::size_t k = 0; k < objects; ++k) {
    vertex_base_[k] = room_unit_.positions.size() + k * mesh_vertices;
    const glm::mat4& m = scene.objects[k].world_from_object;
    const float scale = std::max({glm::length(glm::vec3(m[0])), glm::length(glm::vec3(m[1])),
                                  glm::length(glm::vec3(m[2]))});
    spheres_[k] = {glm::vec3(m * glm::vec4(mesh_centre, 1.0f)), mesh_radius * scale};
  }

  // Type-erased by hand (a std::function of these lambdas would allocate every frame).
  auto vertex_work = [&](int item) { light_vertices(scene, centre, item); };
  run_parallel(static_cast<int>(objects) + 1, call<decltype(vertex_work)>, &vertex_work);
  auto setup_work = [&](int face) { setup_face(scene, centre, face); };
  run_parallel(6, call<decltype(setup_work)>, &setup_work);
  auto raster_work = [&](int item) { raster_band(item / bands_, item % bands_, rgba_out); };
  run_parallel(6 * bands_, call<decltype(raster_work)>, &raster_work);

  stats_ = {};
  for (std::int64_t t : face_setup_triangles_) stats_.triangles += t;
  for (std::int64_t f : item_fragments_) stats_.fragments += f;
}

}  // namespace frameplan::render
