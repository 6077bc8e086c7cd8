#include "frameplan/render/shadows/octree.h"

#include <algorithm>
#include <cmath>

namespace frameplan::render {

bool OctreeNode::leaf() const {
  for (std::int32_t c : children) {
    if (c >= 0) return false;
  }
  return true;
}

std::array<glm::vec4, 4> frustum_side_planes(const glm::mat4& m) {
  auto row = [&m](int i) { return glm::vec4(m[0][i], m[1][i], m[2][i], m[3][i]); };
  return {row(3) + row(0), row(3) - row(0), row(3) + row(1), row(3) - row(1)};
}

void TriangleOctree::build(std::span<const glm::vec4> vertices, int leaf_capacity, int max_depth,
                           std::vector<glm::vec4>& sorted) {
  leaf_capacity_ = std::max(leaf_capacity, 1);
  max_depth_ = max_depth;
  const std::size_t n = vertices.size() / 3;
  nodes_.clear();
  order_.resize(n);
  scratch_.resize(n);
  centroid_.resize(n);
  tri_min_.resize(n);
  tri_max_.resize(n);
  glm::vec3 lo(INFINITY), hi(-INFINITY);
  for (std::size_t t = 0; t < n; ++t) {
    const glm::vec3 a(vertices[3 * t]), b(vertices[3 * t + 1]), c(vertices[3 * t + 2]);
    tri_min_[t] = glm::min(a, glm::min(b, c));
    tri_max_[t] = glm::max(a, glm::max(b, c));
    centroid_[t] = (a + b + c) / 3.0f;
    lo = glm::min(lo, centroid_[t]);
    hi = glm::max(hi, centroid_[t]);
    order_[t] = static_cast<std::uint32_t>(t);
  }
  if (n > 0) build_node(0, static_cast<std::uint32_t>(n), lo, hi, 0);
  sorted.resize(3 * n);
  for (std::size_t k = 0; k < n; ++k) {
    for (int v = 0; v < 3; ++v) sorted[3 * k + v] = vertices[3 * order_[k] + v];
  }
}

std::int32_t TriangleOctree::build_node(std::uint32_t first, std::uint32_t count, glm::vec3 lo,
                                        glm::vec3 hi, int depth) {
  const auto index = static_cast<std::int32_t>(nodes_.size());
  nodes_.push_back({});
  glm::vec3 bmin(INFINITY), bmax(-INFINITY);
  for (std::uint32_t k = first; k < first + count; ++k) {
    bmin = glm::min(bmin, tri_min_[order_[k]]);
    bmax = glm::max(bmax, tri_max_[order_[k]]);
  }
  nodes_[static_cast<std::size_t>(index)].min = bmin;
  nodes_[static_cast<std::size_t>(index)].max = bmax;
  nodes_[static_cast<std::size_t>(index)].first = first;
  nodes_[static_cast<std::size_t>(index)].count = count;
  if (count <= static_cast<std::uint32_t>(leaf_capacity_) || depth >= max_depth_) return index;
  // Partition by the centroid's octant of the cell (a counting sort into 8 buckets).
  const glm::vec3 mid = 0.5f * (lo + hi);
  std::uint32_t bucket_count[8] = {};
  auto octant = [&](std::uint32_t t) {
    const glm::vec3 c = centroid_[t];
    return (c.x > mid.x ? 1 : 0) | (c.y > mid.y ? 2 : 0) | (c.z > mid.z ? 4 : 0);
  };
  for (std::uint32_t k = first; k < first + count; ++k) ++bucket_count[octant(order_[k])];
  int used = 0;
  for (std::uint32_t c : bucket_count) used += c > 0 ? 1 : 0;
  if (used <= 1) return index;  // all centroids in one octant of a cell this small: stop
  std::uint32_t start[8];
  std::uint32_t offset = first;
  for (int o = 0; o < 8; ++o) {
    start[o] = offset;
    offset += bucket_count[o];
  }
  std::uint32_t cursor[8];
  std::copy(start, start + 8, cursor);
  for (std::uint32_t k = first; k < first + count; ++k) {
    scratch_[cursor[octant(order_[k])]++] = order_[k];
  }
  std::copy(scratch_.begin() + first, scratch_.begin() + first + count, order_.begin() + first);
  for (int o = 0; o < 8; ++o) {
    if (bucket_count[o] == 0) continue;
    const glm::vec3 clo((o & 1) ? mid.x : lo.x, (o & 2) ? mid.y : lo.y, (o & 4) ? mid.z : lo.z);
    const glm::vec3 chi((o & 1) ? hi.x : mid.x, (o & 2) ? hi.y : mid.y, (o & 4) ? hi.z : mid.z);
    const std::int32_t child = build_node(start[o], bucket_count[o], clo, chi, depth + 1);
    nodes_[static_cast<std::size_t>(index)].children[o] = child;
  }
  return index;
}

int TriangleOctree::query(const std::array<glm::vec4, 4>& planes,
                          std::vector<std::pair<std::uint32_t, std::uint32_t>>& ranges) const {
  if (nodes_.empty()) return 0;
  auto emit = [&ranges](std::uint32_t first, std::uint32_t count) {
    const std::uint32_t v0 = 3 * first, n = 3 * count;
    if (!ranges.empty() && ranges.back().first + ranges.back().second == v0) {
      ranges.back().second += n;
    } else {
      ranges.emplace_back(v0, n);
    }
  };
  int visited = 0;
  std::int32_t stack[512];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const OctreeNode& node = nodes_[static_cast<std::size_t>(stack[--top])];
    ++visited;
    bool outside = false, inside = true;
    for (const glm::vec4& p : planes) {
      // The box corner farthest along the plane normal, and the nearest.
      const glm::vec3 far_corner(p.x >= 0 ? node.max.x : node.min.x, p.y >= 0 ? node.max.y : node.min.y,
                                 p.z >= 0 ? node.max.z : node.min.z);
      const glm::vec3 near_corner(p.x >= 0 ? node.min.x : node.max.x, p.y >= 0 ? node.min.y : node.max.y,
                                  p.z >= 0 ? node.min.z : node.max.z);
      if (p.x * far_corner.x + p.y * far_corner.y + p.z * far_corner.z + p.w < 0) {
        outside = true;
        break;
      }
      if (p.x * near_corner.x + p.y * near_corner.y + p.z * near_corner.z + p.w < 0) inside = false;
    }
    if (outside) continue;
    if (inside || node.leaf()) {
      emit(node.first, node.count);
      continue;
    }
    // Children in reverse so they pop in order (keeps ranges ascending and mergeable).
    for (int o = 7; o >= 0; --o) {
      if (node.children[o] >= 0 && top < 512) stack[top++] = node.children[o];
    }
  }
  return visited;
}

}  // namespace frameplan::render
