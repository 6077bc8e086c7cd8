// The CPU ray-cast reference every shadow algorithm is judged by: a BVH (binned SAH,
// median split) over triangles in world space (every caster instance, optionally more:
// the room's walls), and an any-hit segment query.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "frameplan/render/mesh.h"
#include "frameplan/render/scene_script.h"

namespace frameplan::render {

class ReferenceRaycaster {
 public:
  ReferenceRaycaster() = default;
  // Every instance of `mesh` (as drawn: already fitted) plus `extra` triangles (the room).
  ReferenceRaycaster(const Mesh& mesh, std::span<const ObjectInstance> objects,
                     const Mesh* extra = nullptr);

  // Whether any triangle crosses the open segment from `from` + t_min along it to `to`
  // (t_min in world units, to step off the surface `from` lies on). Degenerate
  // (zero-area) triangles never block.
  bool occluded(glm::vec3 from, glm::vec3 to, float t_min) const;

  std::size_t triangle_count() const { return tri_a_.size(); }
  std::size_t node_count() const { return nodes_.size(); }

 private:
  struct Node {
    glm::vec3 min, max;
    std::uint32_t first = 0;  // leaf: first triangle; inner: right child (left is next)
    std::uint32_t count = 0;  // 0 for an inner node
  };
  std::uint32_t build(std::uint32_t first, std::uint32_t count, int depth);
  std::vector<glm::vec3> tri_a_, tri_e1_, tri_e2_;
  std::vector<Node> nodes_;
};

}  // namespace frameplan::render
