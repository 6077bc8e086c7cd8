// The inputs of a cost model and the basis terms its frame time is built from.
//
// A cost model predicts a variant's frame-time cost in milliseconds as a non-negative
// combination of basis terms, sum_j theta_j * b_j(x), theta_j >= 0 (docs/design.md decision
// 6). Each basis term is a product of powers of scene features ("lights*pixels",
// "objects^2", "1"), chosen from first principles per algorithm (model_forms.h says which
// and why). Because every feature is non-negative and every theta is, a prediction can
// never be negative.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace frameplan::model {

// What a part of the frame does per frame (work_features.h derives them from a spec or a
// measured configuration, per variant).
enum class Feature : std::uint8_t {
  kLights,         // lights that get a lighting pass (all of them unless illumination low)
  kStaticLights,   // of those, static
  kDynamicLights,  // of those, dynamic
  kPolygons,
  kObjects,
  kParticles,
  kPixels,
  kSceneLights,  // every light in the scene, shaded or not
  kSilhouette,   // objects x sqrt(triangles per object): silhouette edges of smooth meshes
  kSerial,       // 1 while the variant's CPU simulation runs on one thread, else 0
  kParallel,     // 1 while it runs on several threads (past its size threshold), else 0
  // Per-mesh work, the mesh's properties (scene/mesh_properties.h) times the objects:
  kVolumeTriangles,  // expected shadow-volume triangles per light: side quads and caps
  kRasterTriangles,  // triangles past culling per geometry pass (open meshes: every face)
  // Those of the objects in the camera's view (scene::visible_objects): the ones that
  // reach the rasterizer; the rest are clipped away after their vertices are shaded.
  kVisibleTriangles,
  kObjectPixels,  // the pixels the objects in view cover (scene::object_pixels)
  // The shadow volumes on the screen from where each light sits, summed over the lights and
  // the casters (scene::volume_coverage_per_light): the pixels their faces cover (the
  // stencil fill), and the silhouette edges' slivers' screen length (the mesh's expected
  // silhouette edges x the extrusions' span in pixels: the slivers' traversal).
  kVolumePixels,
  kVolumeSpan,
  // The GPU physics world's hashed grid (render/physics/gpu_world.h, gpu_grid_buckets): its
  // table of buckets, cleared, prefix-summed and sorted every step, and the bodies each
  // body's 27-cell lookup scans that share a bucket with a neighbouring cell without being
  // in it (objects / buckets per cell: objects^2 / buckets in all). 0 for other variants.
  kGridBuckets,
  kBucketLoad,
  // Every object's vertices (the mesh's vertices x the objects): shaded in every geometry
  // pass whether or not the object is in view.
  kVertices,
  // The shadow-volume triangles of the casters in view (kVolumeTriangles x visible / all).
  kVisibleVolumeTriangles,
  // The pixels the objects in view fill: kObjectPixels (their bounding discs) x the share of
  // its disc the mesh's silhouette covers (scene::MeshProperties::projected_share).
  kObjectFill,
  // The casters in the lights' cube maps (shadow_map, chan_durand), summed over the lights
  // and the casters (scene::volume_coverage_per_light, cube_faces and cube_texels): the
  // triangles set up in the faces their bounding spheres reach (the faces reached x the
  // mesh's faces: drawn two-sided, every one of them), and the texels their silhouettes
  // fill (the discs' texels x scene::MeshProperties::projected_share).
  kCubeTriangles,
  kCubeTexels,
  // The pixels along the edges of the triangles the objects in view draw:
  // sqrt(kVisibleTriangles x kObjectFill). T triangles sharing F pixels are about F / T
  // pixels each, their edges sqrt(F / T) long: T sqrt(F / T) = sqrt(T F) in all. A
  // rasterizer walks a triangle block by block (llvmpipe: 4 x 4 pixels), so the blocks a
  // triangle touches are its area / 16 plus those its edges cross: where triangles are
  // small, the edges' blocks are most of the fragment work.
  kEdgePixels,
  // The mesh's expected silhouette edges for one light times the objects
  // (scene::MeshProperties::silhouette_edges): the edges a shadow volume extrudes into
  // side quads, which cover far more of the screen than the caps. Unlike kSilhouette
  // (sqrt of the faces), it knows that the open tiger and the closed car, 599 and 1628
  // faces, have the same silhouette (94.9 and 94.8 edges), as their volumes cost alike.
  kSilhouetteEdges,
  // The side quads' screen area: the mesh's side_length (scene/mesh_properties.h) times the
  // objects' extrusions' span in pixels (kVolumeSpan's, summed over the lights): each quad
  // is its edge's length wide and its extrusion long.
  kVolumeSideSpan,
  // The texels along the edges of the triangles set up in the lights' cube maps:
  // sqrt(kCubeTriangles x kCubeTexels), as kEdgePixels is for the camera's view (a caster a
  // few dozen texels across in a 512-texel face has its triangles smaller than a texel).
  kCubeEdgeTexels,
  // The objects' side_length (scene/mesh_properties.h): their silhouettes' expected length
  // per light, in bounding radii.
  kSideLength,
};
inline constexpr int kFeatureCount = 29;

const char* feature_name(Feature f);

// One measured (or queried) point: the features and, for measurements, the frame time.
struct Observation {
  std::array<double, kFeatureCount> features{};
  double frame_ms = 0;  // the measured median
  double sigma_ms = 0;  // its standard error (0: unknown)
  // The part of frame_ms another model already accounts for: under a variant, the base
  // frame's predicted time. The form fits frame_ms - offset_ms, but each row's error is
  // weighed relative to the whole frame_ms, the frame time the accuracy targets are about.
  double offset_ms = 0;
  std::string group;  // for grouped cross-validation, e.g. "lights=8" or "mesh=car"

  double& operator[](Feature f) { return features[static_cast<int>(f)]; }
  double operator[](Feature f) const { return features[static_cast<int>(f)]; }
};

struct Factor {
  Feature feature;
  int exponent = 1;
};

struct BasisTerm {
  std::string name;  // "1", "lights*pixels", "objects^2": derived from the factors
  std::vector<Factor> factors;
  double evaluate(const Observation& x) const;
};

// Parses "1", "lights", "lights*pixels", "objects^2", "parallel*particles". Throws
// std::invalid_argument naming the text and what was expected.
BasisTerm parse_basis_term(const std::string& text);

// A candidate model: the basis terms of one variant's cost.
struct ModelForm {
  std::string name;  // e.g. "volumes: silhouettes + fill"
  std::vector<BasisTerm> terms;
  std::string rationale;  // why these terms, from the algorithm
};

}  // namespace frameplan::model
