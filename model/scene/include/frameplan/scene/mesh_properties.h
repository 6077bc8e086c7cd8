// Mesh properties: what the renderer's per-mesh work depends on besides the face count,
// from the mesh alone (no GL), for the cost models' features (model/work_features.h).
//
// - vertices: the distinct vertices the triangles use.
// - shaded_vertices: the vertex shader invocations llvmpipe makes to draw the mesh once
//   (one instance), from its index order (shaded_vertex_count below). Within a draw,
//   Mesa's vertex splitter (gallium draw_pt_vsplit.c) takes the indices 1023 at a time
//   and, within each run, shades an index again unless it is the last one seen in its slot
//   of a 256-entry cache keyed by index mod 256. The built-in meshes shade 1.08-1.20 per
//   vertex; a 9 600-triangle sphere with its triangles shuffled shaded 3.7 times as many
//   as in strip order, and its frames with shadow maps took markedly longer (`frameplan
//   run`).
// - edges, boundary_edges: edge adjacency as render/edge_adjacency.h builds it (an edge
//   shared by more than two faces splits into records of at most two faces; a face with
//   a repeated vertex index adds no edge).
// - closed: every edge has two faces, none has more, and both run it opposite ways. The
//   renderer culls back faces of a closed mesh only, and the shadow volumes of a mesh
//   that is not closed are two-sided (render/shadows/silhouette.h).
// - silhouette_edges: the expected number of silhouette edges for one light, the light's
//   direction uniform over the sphere (the mesh is small against the room, so a light is
//   close to directional, and its objects have random yaws). A face is lit when the light
//   is on its front side; for a directional light d, two faces with normals n0 and n1
//   disagree with probability angle(n0, n1) / pi. So an interior edge is a silhouette edge
//   with that probability (1 minus it when the two faces run the edge the same way, in
//   two-sided mode), and in two-sided mode a boundary edge always is one.
// - volume_triangles: the expected shadow-volume triangles for one light
//   (render/src/shadows/shadow_volume.cpp): two per unit of each silhouette edge's
//   multiplicity (1 for closed meshes and boundary edges, 2 for a two-sided interior edge)
//   plus the caps: closed, the lit faces twice (the light and the dark cap: a face is lit
//   half the time, so F); two-sided, every face twice (2F).
// - side_length: the expected length of the volume's side quads' bases for one light, in
//   bounding radii (half the bounding box's diagonal, the radius the renderer fits an
//   object to): each edge's length times its expected multiplicity as silhouette_edges and
//   volume_triangles count it (two-sided interior edges twice). A side quad's screen area
//   is its base times its extrusion, so this, not the edge count, is what the quads' fill
//   grows with: a sphere of 2F faces has O(sqrt(F)) silhouette edges but a perimeter of
//   2 pi radii whatever F, and a mesh with a ragged outline (the battleship) has more.
// - raster_triangles: the expected triangles that reach the rasterizer per geometry pass:
//   half of a closed mesh's faces face the viewer, an open mesh is drawn without culling.
// - projected_share: the mean share of the mesh's bounding disc (radius half its bounding
//   box's diagonal, the radius the renderer fits an object to) that its silhouette covers,
//   seen from the scripted camera's elevation (scene/features.h camera_elevation_sine())
//   over all yaws: the share of the disc scene::object_pixels counts that the object's
//   fragments fill.
//
// The built-in meshes' properties are a table (builtin_mesh_properties): model/ does not
// link render, which builds the meshes; tests/render/mesh_properties_test.cpp recomputes
// every entry from the real meshes, with this file's formulas and with the renderer's own
// silhouette and volume code over many light directions, so the two cannot drift.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace frameplan::scene {

struct MeshProperties {
  std::int64_t faces = 0;
  std::int64_t vertices = 0;
  std::int64_t edges = 0;
  std::int64_t boundary_edges = 0;
  bool closed = false;
  double silhouette_edges = 0;  // expected per light
  double volume_triangles = 0;  // expected per light
  double raster_triangles = 0;  // expected per geometry pass
  double projected_share = 0;   // of its bounding disc its silhouette covers, on average
  double shaded_vertices = 0;   // vertex shader invocations per draw of one instance
  double side_length = 0;       // expected per light, in bounding radii
};

struct BuiltinMeshProperties {
  const char* name;
  MeshProperties properties;
};

// The table, in scene::kBuiltinMeshes order.
const std::array<BuiltinMeshProperties, 4>& builtin_mesh_properties();

// The properties of a built-in mesh by name, or nullptr.
const MeshProperties* find_builtin_mesh_properties(const std::string& name);

// The vertex shader invocations of one draw of these triangles, in this order, on
// llvmpipe: runs of 1023 indices (341 triangles), each with an empty 256-entry direct-mapped
// cache (slot = index mod 256); an index is shaded unless its slot holds it.
std::int64_t shaded_vertex_count(const std::vector<std::array<std::int64_t, 3>>& triangles);

// The built-in meshes' shaded vertices per face, lowest and highest (0.56 and 0.61): the
// index orders every shipped model was measured with.
std::array<double, 2> builtin_shaded_per_face();
// A mesh whose index order shades more than 1.5 times the built-ins' highest per face:
// its re-shaded vertices are a cost no fitted form counts (predict and plan say so). The
// 96 x 50 sphere in strip order shades 0.79 per face, and the models predict its frames
// with shadow maps closely; shuffled, 2.90, and they predict it far under what it takes
// (`frameplan run --frames 40`, pinned to the faster CPU, one object, 8 dynamic lights).
bool shades_past_builtins(const MeshProperties& mesh);

// Computed from positions and counter-clockwise triangles (indices into positions). Throws
// std::invalid_argument for an index out of range.
MeshProperties mesh_properties(const std::vector<std::array<double, 3>>& positions,
                               const std::vector<std::array<std::int64_t, 3>>& triangles);

// Computed from an OBJ file (`v` and `f` lines; faces triangulated as fans, indices `v`,
// `v/vt`, `v//vn`, `v/vt/vn`, negative = relative, as render/mesh.h load_obj reads them;
// coordinates past a float's range refused, as it refuses them). Throws SpecError naming
// the file and line. Memoised by path, size and modification time (a file rewritten to
// the same size within the file system's timestamp resolution is not read again).
MeshProperties obj_mesh_properties(const std::string& path);

// A spec's mesh: a built-in's table entry by name, else obj_mesh_properties of the path.
MeshProperties mesh_properties_of(const std::string& name_or_path);

// For a measured row whose mesh is unknown (neither a built-in name nor face count): a
// closed, genus-0 mesh of `faces` triangles (V = F/2 + 2, E = 3F/2), its expected
// silhouette the closed built-ins' mean silhouette_edges / sqrt(faces) times sqrt(faces)
// (a smooth surface's silhouette crosses O(sqrt(F)) of its faces), its side_length their
// mean (a silhouette's length does not grow with the faces).
MeshProperties estimated_mesh_properties(std::int64_t faces);

}  // namespace frameplan::scene
