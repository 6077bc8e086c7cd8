#include "frameplan/render/shadows/reference_raycast.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>

namespace frameplan::render {
namespace {

constexpr std::uint32_t kLeafSize = 4;

struct Prim {
  glm::vec3 min, max, centre;
};

}  // namespace

ReferenceRaycaster::ReferenceRaycaster(const Mesh& mesh, std::span<const ObjectInstance> objects,
                                       const Mesh* extra) {
  auto add = [this](const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
    const glm::vec3 e1 = b - a, e2 = c - a;
    if (glm::length(glm::cross(e1, e2)) <= 0.0f) return;  // zero area: blocks nothing
    tri_a_.push_back(a);
    tri_e1_.push_back(e1);
    tri_e2_.push_back(e2);
  };
  for (const ObjectInstance& o : objects) {
    for (const auto& t : mesh.triangles) {
      glm::vec3 p[3];
      for (int k = 0; k < 3; ++k) {
        p[k] = glm::vec3(o.world_from_object * glm::vec4(mesh.positions[t[k]], 1.0f));
      }
      add(p[0], p[1], p[2]);
    }
  }
  if (extra != nullptr) {
    for (const auto& t : extra->triangles) {
      add(extra->positions[t[0]], extra->positions[t[1]], extra->positions[t[2]]);
    }
  }
  if (!tri_a_.empty()) {
    nodes_.reserve(2 * tri_a_.size() / kLeafSize + 2);
    build(0, static_cast<std::uint32_t>(tri_a_.size()), 0);
  }
}

std::uint32_t ReferenceRaycaster::build(std::uint32_t first, std::uint32_t count, int depth) {
  const auto index = static_cast<std::uint32_t>(nodes_.size());
  nodes_.push_back({});
  glm::vec3 lo(INFINITY), hi(-INFINITY), clo(INFINITY), chi(-INFINITY);
  for (std::uint32_t i = first; i < first + count; ++i) {
    const glm::vec3 a = tri_a_[i], b = a + tri_e1_[i], c = a + tri_e2_[i];
    lo = glm::min(lo, glm::min(a, glm::min(b, c)));
    hi = glm::max(hi, glm::max(a, glm::max(b, c)));
    const glm::vec3 centre = (a + b + c) / 3.0f;
    clo = glm::min(clo, centre);
    chi = glm::max(chi, centre);
  }
  nodes_[index].min = lo;
  nodes_[index].max = hi;
  const glm::vec3 extent = chi - clo;
  const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
  if (count <= kLeafSize || depth > 40 || extent[axis] <= 0.0f) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  // Median split on the widest centroid axis (robust and good enough for a reference).
  std::vector<std::uint32_t> order(count);
  std::iota(order.begin(), order.end(), first);
  auto centre_of = [this, axis](std::uint32_t i) {
    return tri_a_[i][axis] + (tri_e1_[i][axis] + tri_e2_[i][axis]) / 3.0f;
  };
  const std::uint32_t half = count / 2;
  std::nth_element(order.begin(), order.begin() + half, order.end(),
                   [&](std::uint32_t x, std::uint32_t y) { return centre_of(x) < centre_of(y); });
  std::vector<glm::vec3> a(count), e1(count), e2(count);
  for (std::uint32_t k = 0; k < count; ++k) {
    a[k] = tri_a_[order[k]];
    e1[k] = tri_e1_[order[k]];
    e2[k] = tri_e2_[order[k]];
  }
  std::copy(a.begin(), a.end(), tri_a_.begin() + first);
  std::copy(e1.begin(), e1.end(), tri_e1_.begin() + first);
  std::copy(e2.begin(), e2.end(), tri_e2_.begin() + first);
  build(first, half, depth + 1);
  const std::uint32_t right = build(first + half, count - half, depth + 1);
  nodes_[index].first = right;
  nodes_[index].count = 0;
  return index;
}

bool ReferenceRaycaster::occluded(glm::vec3 from, glm::vec3 to, float t_min) const {
  if (nodes_.empty()) return false;
  const glm::vec3 delta = to - from;
  const float length = glm::length(delta);
  if (!(length > t_min)) return false;
  const glm::vec3 dir = delta / length;
  const glm::vec3 inv(1.0f / dir.x, 1.0f / dir.y, 1.0f / dir.z);
  // Stop just short of the light: a light on a surface does not shadow itself.
  const float t_max = length * (1.0f - 1e-5f);
  std::uint32_t stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    // Slab test.
    float t0 = t_min, t1 = t_max;
    bool miss = false;
    for (int k = 0; k < 3 && !miss; ++k) {
      float near = (node.min[k] - from[k]) * inv[k];
      float far = (node.max[k] - from[k]) * inv[k];
      if (near > far) std::swap(near, far);
      if (std::isnan(near) || std::isnan(far)) {  // dir[k] == 0 and on the slab's plane
        if (from[k] < node.min[k] || from[k] > node.max[k]) miss = true;
        continue;
      }
      t0 = std::max(t0, near);
      t1 = std::min(t1, far * (1.0f + 1e-6f));
      if (t0 > t1) miss = true;
    }
    if (miss) continue;
    if (node.count == 0) {
      stack[top++] = node.first;
      stack[top++] = static_cast<std::uint32_t>(&node - nodes_.data()) + 1;
      continue;
    }
    for (std::uint32_t i = node.first; i < node.first + node.count; ++i) {
      // Moller-Trumbore.
      const glm::vec3 p = glm::cross(dir, tri_e2_[i]);
      const float det = glm::dot(tri_e1_[i], p);
      if (std::fabs(det) < 1e-12f) continue;
      const float inv_det = 1.0f / det;
      const glm::vec3 s = from - tri_a_[i];
      const float u = glm::dot(s, p) * inv_det;
      if (u < 0.0f || u > 1.0f) continue;
      const glm::vec3 q = glm::cross(s, tri_e1_[i]);
      const float v = glm::dot(dir, q) * inv_det;
      if (v < 0.0f || u + v > 1.0f) continue;
      const float t = glm::dot(tri_e2_[i], q) * inv_det;
      if (t > t_min && t < t_max) return true;
    }
  }
  return false;
}

}  // namespace frameplan::render
