// Edge adjacency: each edge of a mesh and the one or two faces that share it.
//
// The shadow-volume algorithms (render/shadows/) find silhouette edges from it: an
// edge whose two faces face the light differently, or (open meshes) a boundary edge
// with one face. `face0` is the first face found with the edge and v0 -> v1 is the
// edge's direction in face0's winding (so extrusion can keep a consistent winding);
// `face1` is the other face (running v1 -> v0 in a consistently oriented mesh; one that
// runs v0 -> v1 too is counted in `misoriented_edges`) or kNoFace. An edge shared by more than two
// faces (a non-manifold OBJ) is split into several records of at most two faces each
// and counted in `non_manifold_edges`. Degenerate faces (a repeated vertex index) are
// counted and contribute no edge.
#pragma once

#include <cstdint>
#include <vector>

#include "frameplan/render/mesh.h"

namespace frameplan::render {

struct Edge {
  std::uint32_t v0 = 0;
  std::uint32_t v1 = 0;
  std::uint32_t face0 = 0;
  std::uint32_t face1 = 0;  // kNoFace for a boundary edge
};

struct EdgeAdjacency {
  static constexpr std::uint32_t kNoFace = 0xffffffffu;
  std::vector<Edge> edges;
  std::int64_t boundary_edges = 0;      // edges with one face
  std::int64_t non_manifold_edges = 0;  // edge records beyond the first for a >2-face edge
  std::int64_t degenerate_faces = 0;    // faces with a repeated vertex index
  std::int64_t misoriented_edges = 0;   // both faces run the edge the same way

  // Every edge has exactly two faces and no edge has more: a closed 2-manifold.
  bool closed() const { return boundary_edges == 0 && non_manifold_edges == 0 && !edges.empty();
  }
  // closed() and every edge runs opposite ways in its two faces.
  bool closed_and_oriented() const { return closed() && misoriented_edges == 0; }
};

EdgeAdjacency build_edge_adjacency(const Mesh& mesh);

}  // namespace frameplan::render
