// TriangleOctree: shadow-volume triangles sorted into an octree over their centroids
// (Rautenbach et al 2008; octree_sse keeps one per static light). Every node's triangles
// are contiguous (a node's range is its subtree's), node bounds are the union of its
// triangles' bounds (a loose octree), so a query returns few, merged vertex ranges.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace frameplan::render {

struct OctreeNode {
  glm::vec3 min{0.0f}, max{0.0f};
  std::uint32_t first = 0;  // first triangle of the subtree
  std::uint32_t count = 0;  // triangles in the subtree
  std::int32_t children[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
  bool leaf() const;
};

// The four side planes of a view frustum (a x + b y + c z + d >= 0 inside) from a
// view-projection matrix. Near and far are left out: depth-fail counting (with depth
// clamp) needs every volume triangle behind a pixel, however far.
std::array<glm::vec4, 4> frustum_side_planes(const glm::mat4& view_proj);

class TriangleOctree {
 public:
  // `vertices`: 3 per triangle, finite (w = 1). Writes them reordered (leaves contiguous)
  // to `sorted` (resized). Reuses its storage between builds.
  void build(std::span<const glm::vec4> vertices, int leaf_capacity, int max_depth,
             std::vector<glm::vec4>& sorted);
  // Appends to `ranges` (first vertex, vertex count) the triangles of the nodes that may
  // intersect the frustum, adjacent ranges merged; returns the nodes visited.
  int query(const std::array<glm::vec4, 4>& planes,
            std::vector<std::pair<std::uint32_t, std::uint32_t>>& ranges) const;

  const std::vector<OctreeNode>& nodes() const { return nodes_; }
  std::size_t triangle_count() const { return order_.size(); }

 private:
  std::int32_t build_node(std::uint32_t first, std::uint32_t count, glm::vec3 lo, glm::vec3 hi,
                          int depth);
  std::vector<OctreeNode> nodes_;
  std::vector<std::uint32_t> order_, scratch_;
  std::vector<glm::vec3> centroid_, tri_min_, tri_max_;
  int leaf_capacity_ = 64;
  int max_depth_ = 6;
};

}  // namespace frameplan::render
