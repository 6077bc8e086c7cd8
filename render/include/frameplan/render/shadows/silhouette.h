// Silhouette extraction on the CPU from the edge adjacency, scalar and SSE2 (the SSE2
// kernel gives exactly the scalar result; Rautenbach et al 2008, C2).
//
// A face is lit when its plane has the light strictly on its front side. Each edge gets a
// signed multiplicity m (a multiple of the direction v0 -> v1) of shadow-volume side
// quads: closed mode (a closed, consistently oriented mesh: the volume of the lit faces)
// counts only lit faces, +1 for face0, -1 for face1; two-sided mode (open meshes, where
// any face casts from either side) orients every face towards the light, so an unlit
// face counts flipped. A boundary edge (one face) therefore always is a silhouette edge
// in two-sided mode.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "frameplan/render/edge_adjacency.h"
#include "frameplan/render/mesh.h"

namespace frameplan::render {

// Face planes in structure-of-arrays form, padded to a multiple of 4 with planes that are
// never lit.
struct FacePlanes {
  std::vector<float> nx, ny, nz, d;  // n . x + d = 0, n = (p1 - p0) x (p2 - p0)
  std::int64_t faces = 0;
};
FacePlanes make_face_planes(const std::vector<glm::vec3>& positions,
                            const std::vector<std::array<std::uint32_t, 3>>& triangles);

// Edges in structure-of-arrays form, with the sign of face1's run (+1 when it runs
// v1 -> v0, -1 when misoriented) folded into `sign1` (0 for a boundary edge).
struct SilhouetteEdges {
  std::vector<std::uint32_t> f0, f1;  // f1 == f0 for a boundary edge (sign1 0)
  std::vector<std::int8_t> sign1;
};
SilhouetteEdges make_silhouette_edges(const Mesh& mesh, const EdgeAdjacency& adjacency);

struct SilhouetteEdge {
  std::uint32_t edge = 0;
  std::int32_t multiplicity = 0;  // -2..2, never 0
  bool operator==(const SilhouetteEdge&) const = default;
};

enum class SilhouetteKernel { kScalar, kSse2 };

// `lit` gets one byte per face (size planes.nx.size()); `out` gets the silhouette edges
// in edge order (capacity reserved by the caller avoids allocation). Returns out.size().
std::size_t extract_silhouette(SilhouetteKernel kernel, const FacePlanes& planes,
                               const SilhouetteEdges& edges, glm::vec3 light, bool two_sided,
                               std::vector<std::uint8_t>& lit, std::vector<SilhouetteEdge>& out);

}  // namespace frameplan::render
