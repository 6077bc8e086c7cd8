// Thakur, Cheng & Miura 2003's light-centred angular lookup table, the CPU half of the
// `thakur` shadow algorithm (render/src/shadows/thakur.cpp uploads it; GL-free so the
// table build is benchmarked and tested alone).
//
// Per light, the ridge (silhouette) edges of every caster are found from the edge
// adjacency (silhouette.h); the faces they enclose (the lit faces, bounded by the
// ridge-edge loops: the inexact silhouette) are projected onto six cube faces of
// `size` x `size` angular cells around the light and rasterised into them, each cell
// keeping the nearest caster distance of the spans that cover it. A lit-pass fragment
// farther from the light than its cell's value is in shadow: a lookup, with no ray or
// shadow-polygon test per pixel.
//
// Discretisation and its error: a cell is covered when its centre lies inside a
// projected span, so shadow edges are placed to within half a cell (up to about
// 0.35 x 90/size degrees, seen from the light, on a whole face; less on a face cropped to
// its casters). A covered cell stores, per span, the
// largest distance of the span's three corners (the span's far end), so the caster's own
// lit side is never self-shadowed; a receiver closer to the caster than that (contact
// shadows within one face's depth extent) is lit. A span is drawn on a cube face only when
// all its corners lie in front of the light on that face's axis; casters closer to the
// light than their own size may therefore lose spans across face seams.
//
// Faces are in GL cube-map order (+X, -X, +Y, -Y, +Z, -Z) with the GL spec's (sc, tc)
// orientation, rows by increasing tc, so each face uploads to a GL cube map as is.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "frameplan/render/edge_adjacency.h"
#include "frameplan/render/mesh.h"
#include "frameplan/render/shadows/silhouette.h"

namespace frameplan::render {

class AngularTable {
 public:
  // A cell no span covers.
  static constexpr float kEmpty = 1.0e30f;

  // `size` cells per face edge (16..1024). Everything is allocated here: clear() and
  // add_caster() allocate nothing once `lit`/`silhouette` scratch reached its size.
  AngularTable(const Mesh& mesh, const EdgeAdjacency& adjacency, int size);

  void clear();
  // Crops face `face` to the part [x0, x1] x [y0, y1] of its (sc / ma, tc / ma) square, so
  // its cells cover only that part at the same count (thakur fits the table to the
  // casters, as the shadow maps are fitted); an empty part (x0 >= x1 or y0 >= y1) leaves
  // the face out. Every face is whole until cropped; clear() keeps the crops.
  void set_face_crop(int face, float x0, float x1, float y0, float y1);
  // Adds one instance of the mesh as a caster for a light at `light` (world space).
  // Returns the silhouette (ridge) edges found; spans() counts the faces rasterised.
  std::int64_t add_caster(const glm::mat4& world_from_object, glm::vec3 light);

  int size() const { return size_; }
  std::int64_t spans() const { return spans_; }
  // size x size distances, row-major (rows by increasing tc).
  const std::vector<float>& face(int i) const { return table_[static_cast<std::size_t>(i)]; }
  // The value a lookup in direction `d` from the light reads (nearest cell; kEmpty outside
  // the face's crop).
  float lookup(glm::vec3 d) const;

 private:
  void rasterise(int face, glm::vec3 a, glm::vec3 b, glm::vec3 c, float far);

  const Mesh* mesh_;
  int size_;
  std::array<std::vector<float>, 6> table_;
  std::array<std::array<float, 4>, 6> crop_;  // x0, x1, y0, y1 per face
  // The cells written since the last clear, per face: x0, x1, y0, y1 (x0 > x1: none).
  static constexpr std::array<int, 4> kClean = {1 << 30, -1, 1 << 30, -1};
  std::array<std::array<int, 4>, 6> dirty_;
  FacePlanes planes_;
  SilhouetteEdges edges_;
  bool two_sided_;
  std::vector<glm::vec3> world_;
  std::vector<std::uint8_t> lit_;
  std::vector<SilhouetteEdge> silhouette_;
  std::int64_t spans_ = 0;
};

// GL cube-map face coordinates of direction `d` on face `face` (0..5): the major-axis
// value `ma` (positive when d points into the face) and (sc, tc) per the GL spec's table.
void cube_face_coords(int face, glm::vec3 d, float& ma, float& sc, float& tc);

}  // namespace frameplan::render
