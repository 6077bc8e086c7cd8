#include "frameplan/render/shadows/angular_table.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

namespace frameplan::render {

void cube_face_coords(int face, glm::vec3 d, float& ma, float& sc, float& tc) {
  switch (face) {
    case 0: ma = d.x; sc = -d.z; tc = -d.y; break;
    case 1: ma = -d.x; sc = d.z; tc = -d.y; break;
    case 2: ma = d.y; sc = d.x; tc = d.z; break;
    case 3: ma = -d.y; sc = d.x; tc = -d.z; break;
    case 4: ma = d.z; sc = d.x; tc = -d.y; break;
    default: ma = -d.z; sc = -d.x; tc = -d.y; break;
  }
}

AngularTable::AngularTable(const Mesh& mesh, const EdgeAdjacency& adjacency, int size)
    : mesh_(&mesh), size_(size) {
  if (size < 16 || size > 1024) {
    throw std::invalid_argument("angular table size must be 16 to 1024, got " + std::to_string(size));
  }
  const std::size_t cells = static_cast<std::size_t>(size_) * static_cast<std::size_t>(size_);
  for (auto& face : table_) face.assign(cells, kEmpty);
  for (auto& c : crop_) c = {-1.0f, 1.0f, -1.0f, 1.0f};
  for (auto& d : dirty_) d = kClean;
  planes_ = make_face_planes(mesh.positions, mesh.triangles);
  edges_ = make_silhouette_edges(mesh, adjacency);
  two_sided_ = !adjacency.closed_and_oriented();
  world_.resize(mesh.positions.size());
  silhouette_.reserve(adjacency.edges.size());
  lit_.reserve(planes_.nx.size());
}

void AngularTable::set_face_crop(int face, float x0, float x1, float y0, float y1) {
  crop_[static_cast<std::size_t>(face)] = {x0, x1, y0, y1};
}

void AngularTable::clear() {
  // Only the cells written since the last clear: a face no caster reached, or the part of
  // one outside its casters, is already empty.
  for (std::size_t f = 0; f < table_.size(); ++f) {
    std::array<int, 4>& d = dirty_[f];
    for (int y = d[2]; y <= d[3]; ++y) {
      float* row = table_[f].data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(size_);
      std::fill(row + d[0], row + d[1] + 1, kEmpty);
    }
    d = kClean;
  }
  spans_ = 0;
}

std::int64_t AngularTable::add_caster(const glm::mat4& world_from_object, glm::vec3 light) {
  const Mesh& mesh = *mesh_;
  const glm::vec3 local = glm::vec3(glm::inverse(world_from_object) * glm::vec4(light, 1.0f));
  const auto ridge = static_cast<std::int64_t>(
      extract_silhouette(SilhouetteKernel::kSse2, planes_, edges_, local, two_sided_, lit_, silhouette_));
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    world_[v] = glm::vec3(world_from_object * glm::vec4(mesh.positions[v], 1.0f)) - light;
  }
  // The spans inside the ridge-edge loops: the lit faces (every face in two-sided mode,
  // where an unlit face casts from its other side).
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    if (!two_sided_ && lit_[f] == 0) continue;
    const auto& t = mesh.triangles[f];
    const glm::vec3 a = world_[t[0]], b = world_[t[1]], c = world_[t[2]];
    const float far = std::max({glm::length(a), glm::length(b), glm::length(c)});
    // Only the cube faces every corner lies in front of (rasterise's own test, made here
    // once per axis rather than per face).
    const glm::vec3 lo = glm::min(a, glm::min(b, c)), hi = glm::max(a, glm::max(b, c));
    for (int axis = 0; axis < 3; ++axis) {
      if (lo[axis] > 1.0e-4f) rasterise(2 * axis, a, b, c, far);
      if (hi[axis] < -1.0e-4f) rasterise(2 * axis + 1, a, b, c, far);
    }
    ++spans_;
  }
  return ridge;
}

float AngularTable::lookup(glm::vec3 d) const {
  const glm::vec3 a = glm::abs(d);
  const int face = (a.x >= a.y && a.x >= a.z) ? (d.x >= 0 ? 0 : 1)
                   : (a.y >= a.z)             ? (d.y >= 0 ? 2 : 3)
                                              : (d.z >= 0 ? 4 : 5);
  float ma = 0, sc = 0, tc = 0;
  cube_face_coords(face, d, ma, sc, tc);
  const std::array<float, 4>& crop = crop_[static_cast<std::size_t>(face)];
  const float u = (sc / ma - crop[0]) / (crop[1] - crop[0]);
  const float v = (tc / ma - crop[2]) / (crop[3] - crop[2]);
  if (!(crop[0] < crop[1] && crop[2] < crop[3]) || u < 0.0f || u > 1.0f || v < 0.0f || v > 1.0f) {
    return kEmpty;
  }
  const float n = static_cast<float>(size_);
  const int x = std::clamp(static_cast<int>(u * n), 0, size_ - 1);
  const int y = std::clamp(static_cast<int>(v * n), 0, size_ - 1);
  return table_[static_cast<std::size_t>(face)][static_cast<std::size_t>(y) * static_cast<std::size_t>(size_) +
                                                static_cast<std::size_t>(x)];
}

void AngularTable::rasterise(int face, glm::vec3 a, glm::vec3 b, glm::vec3 c, float far) {
  const std::array<float, 4>& crop = crop_[static_cast<std::size_t>(face)];
  if (!(crop[0] < crop[1] && crop[2] < crop[3])) return;
  float px[3], py[3];
  const glm::vec3 p[3] = {a, b, c};
  const float n = static_cast<float>(size_);
  for (int k = 0; k < 3; ++k) {
    float ma = 0, sc = 0, tc = 0;
    cube_face_coords(face, p[k], ma, sc, tc);
    if (!(ma > 1.0e-4f)) return;
    px[k] = (sc / ma - crop[0]) / (crop[1] - crop[0]) * n;
    py[k] = (tc / ma - crop[2]) / (crop[3] - crop[2]) * n;
  }
  const float area = (px[1] - px[0]) * (py[2] - py[0]) - (py[1] - py[0]) * (px[2] - px[0]);
  if (area == 0.0f) return;
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min({px[0], px[1], px[2]}))));
  const int x1 = std::min(size_ - 1, static_cast<int>(std::ceil(std::max({px[0], px[1], px[2]}))));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min({py[0], py[1], py[2]}))));
  const int y1 = std::min(size_ - 1, static_cast<int>(std::ceil(std::max({py[0], py[1], py[2]}))));
  if (x0 > x1 || y0 > y1) return;
  const float sign = area > 0.0f ? 1.0f : -1.0f;
  // A cell is covered when its centre passes all three edge tests.
  const auto inside = [&](int x, float cy) {
    const float cx = static_cast<float>(x) + 0.5f;
    for (int k = 0; k < 3; ++k) {
      const int j = (k + 1) % 3;
      const float e = (px[j] - px[k]) * (cy - py[k]) - (py[j] - py[k]) * (cx - px[k]);
      if (!(sign * e >= 0.0f)) return false;
    }
    return true;
  };
  // Each edge test is linear in the centre's x along a row, so a row's covered cells are
  // one run. On a span a few cells wide the cells are tested one by one; on a wider one the
  // run's ends come from the edges' crossings with the row and the exact test moves each
  // end to the last cell that passes (a crossing's rounding can misplace it), the cells
  // between filled untested.
  const bool narrow = x1 - x0 < 4;
  // Per edge: the crossing's x on row cy is cross0 + cross_slope * cy; it bounds the run
  // from above where the test falls with x (bounds == 1), from below where it rises (-1);
  // a horizontal edge passes or fails a whole row (bounds == 0).
  float cross0[3], cross_slope[3];
  int bounds[3];
  for (int k = 0; k < 3; ++k) {
    const int j = (k + 1) % 3;
    const float ex = px[j] - px[k], dy = py[j] - py[k];
    bounds[k] = sign * dy > 0.0f ? 1 : sign * dy < 0.0f ? -1 : 0;
    cross_slope[k] = bounds[k] != 0 ? ex / dy : 0.0f;
    cross0[k] = bounds[k] != 0 ? px[k] - cross_slope[k] * py[k] : sign * ex;
  }
  std::vector<float>& cells = table_[static_cast<std::size_t>(face)];
  std::array<int, 4>& dirty = dirty_[static_cast<std::size_t>(face)];
  for (int y = y0; y <= y1; ++y) {
    const float cy = static_cast<float>(y) + 0.5f;
    float* row = cells.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(size_);
    int first = x1 + 1, last = x0 - 1;
    if (narrow) {
      for (int x = x0; x <= x1; ++x) {
        if (!inside(x, cy)) continue;
        row[x] = std::min(row[x], far);
        first = std::min(first, x);
        last = x;
      }
    } else {
      float lo = static_cast<float>(x0) + 0.5f, hi = static_cast<float>(x1) + 0.5f;
      bool empty = false;
      for (int k = 0; k < 3; ++k) {
        if (bounds[k] == 0) {
          empty = empty || !(cross0[k] * (cy - py[k]) >= 0.0f);
        } else {
          const float cross = cross0[k] + cross_slope[k] * cy;
          if (bounds[k] > 0) hi = std::min(hi, cross);
          else lo = std::max(lo, cross);
        }
      }
      if (empty) continue;
      first = std::clamp(static_cast<int>(std::ceil(lo - 0.5f)), x0, x1);
      last = std::clamp(static_cast<int>(std::floor(hi - 0.5f)), x0, x1);
      // The run's first cell: from the crossing's, left while the cells pass; where that
      // cell fails, its left neighbour starts the run or it lies further right (none: the
      // row is empty).
      if (inside(first, cy) || (first > x0 && inside(--first, cy))) {
        while (first > x0 && inside(first - 1, cy)) --first;
      } else {
        ++first;
        while (first <= x1 && !inside(first, cy)) ++first;
        if (first > x1) continue;
      }
      // Its last cell, the first one known to pass: right while the cells pass, or left to
      // the last that does.
      last = std::max(last, first);
      if (inside(last, cy)) {
        while (last < x1 && inside(last + 1, cy)) ++last;
      } else {
        while (!inside(last - 1, cy)) --last;
        --last;
      }
      for (int x = first; x <= last; ++x) row[x] = std::min(row[x], far);
    }
    if (first > last) continue;
    dirty[0] = std::min(dirty[0], first);
    dirty[1] = std::max(dirty[1], last);
    dirty[2] = std::min(dirty[2], y);
    dirty[3] = std::max(dirty[3], y);
  }
}

}  // namespace frameplan::render
