#include "frameplan/render/edge_adjacency.h"

#include <unordered_map>

namespace frameplan::render {

EdgeAdjacency build_edge_adjacency(const Mesh& mesh) {
  EdgeAdjacency out;
  out.edges.reserve(mesh.triangles.size() * 3 / 2 + 1);
  // Sorted vertex pair -> the latest record for that edge.
  std::unordered_map<std::uint64_t, std::uint32_t> index;
  index.reserve(mesh.triangles.size() * 2);
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto& t = mesh.triangles[f];
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) {
      ++out.degenerate_faces;
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t p = t[k];
      const std::uint32_t q = t[(k + 1) % 3];
      const std::uint64_t key = p < q ? (std::uint64_t{p} << 32 | q) : (std::uint64_t{q} << 32 | p);
      auto it = index.find(key);
      if (it != index.end() && out.edges[it->second].face1 == EdgeAdjacency::kNoFace) {
        Edge& e = out.edges[it->second];
        e.face1 = f;
        if (e.v0 == p) ++out.misoriented_edges;
        continue;
      }
      if (it != index.end()) ++out.non_manifold_edges;
      const auto record = static_cast<std::uint32_t>(out.edges.size());
      out.edges.push_back(Edge{p, q, f, EdgeAdjacency::kNoFace});
      index[key] = record;
    }
  }
  for (const Edge& e : out.edges) {
    if (e.face1 == EdgeAdjacency::kNoFace) ++out.boundary_edges;
  }
  return out;
}

}  // namespace frameplan::render
