// The features each part of a frame works on, from what a spec (or a measured
// configuration) calls for, per variant.
//
// Most features are the spec's counts. Four depend on a variant's own settings, which
// the code that runs it fixes, so the spec determines them too (no fitted thresholds):
// - Lights shaded per frame. Illumination low gives a lighting pass to only the
//   kIlluminationLowMaxLights most important lights (render/lighting/illumination.h,
//   IlluminationSettings::low_max_lights, left at its default by the frame harness; a test
//   pins the two together). With illumination low in a frame every per-light part (the
//   base frame's additive passes, a shadow algorithm's per-light work, shading) runs per
//   shaded light, so `lights` is min(lights, N) for all of them, the static and dynamic
//   counts keep the scene's shares, and `scene_lights` keeps the scene's count (the
//   importance ranking and the light upload still see every light).
// - serial / parallel. The CPU physics world runs its loops on OpenMP threads from
//   kPhysicsParallelMinBodies bodies on (sim/src/physics/world.cpp), the CPU particle
//   update from kParticlesParallelMinLive live particles on (four blocks of 4096,
//   sim/src/particles/particle_system.cpp); a variant keeps particle_share() of the spec's
//   particles alive (sim/particles/settings.h). Past the threshold a step pays a fixed
//   cost for waking the threads and a different per-item cost (split over the threads,
//   plus their synchronisation, which can make it higher), so the cost changes shape
//   there: "serial*objects" and "parallel + parallel*objects" are separate terms. The
//   thresholds are those of the code the reference dataset was measured with (its rows
//   name the git revision); when the simulations' threading changes, re-measure and move
//   them with it (a step in the wrong place shows in the held-out errors of the counts
//   beside it).
// - grid_buckets / bucket_load (physics.gpu.* only): the GPU world's hashed grid has
//   gpu_grid_buckets(objects) buckets, and each body's 27-cell lookup walks the bodies of
//   its cells' buckets, objects / buckets per bucket (data/perf/84017e46351272e3/README.md
//   measures the step falling where one more body doubles the table).
// - silhouette: objects x sqrt(triangles per object). The silhouette of a smooth mesh
//   crosses O(sqrt(F)) of its F faces; shadow volumes extrude those edges (the built-in
//   meshes are scaled to one bounding radius, so screen coverage does not tell them apart).
// - Per-mesh work: the mesh's expected shadow-volume triangles per light, its triangles
//   past culling per pass, its vertices, its expected silhouette edges per light and their
//   length (scene/mesh_properties.h), each times the objects. A spec's mesh gives them (the
//   built-in table or the OBJ file); a measured row's mesh is the built-in its spec names
//   or whose face count it has. The silhouette's edges were tried once on rows with few
//   meshes at many objects, with forms that also had the volume triangles, and lowered no
//   held-out error; on rows with 5 to 125 objects of every mesh, the forms that count the
//   side quads by them cut the shadows' p95 held out by mesh to within the targets: the open
//   tiger's volumes cost what the closed car's do (the same 95 silhouette edges), which a
//   fit to closed meshes, whose caps grow with their silhouettes, cannot see in their
//   faces (data/perf/6aec72d885c7b916/README.md).
// - The side quads on the screen: the silhouette's length times the extrusions' span
//   (volume_side_span), beside the edges times the span (volume_span): a quad is its edge's
//   length wide, and a rasterizer walks its sliver block by block whatever its width.
// - Cube maps: the faces the casters reach from where each light sits times the mesh's
//   faces, and the texels their discs cover times its projected_share (scene/layout.h,
//   VolumeCoverage), each summed over the lights; and the texels along the triangles'
//   edges there, sqrt(cube_triangles x cube_texels) (cube_edge_texels), as edge_pixels is
//   for the camera.
// - The camera's view: the objects in view and the pixels their bounding spheres cover
//   (scene/layout.h, ViewCoverage); the in-view share of the triangles past culling
//   (visible_triangles), the fill their silhouettes cover (object_fill = object_pixels x
//   projected_share), and the pixels along those triangles' edges, sqrt(visible_triangles
//   x object_fill) (edge_pixels).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "frameplan/model/basis.h"
#include "frameplan/scene/mesh_properties.h"

namespace frameplan::scene {
struct Features;
}

namespace frameplan::model {

inline constexpr int kIlluminationLowMaxLights = 8;
inline constexpr int kPhysicsParallelMinBodies = 512;
inline constexpr int kParticlesParallelMinLive = 4 * 4096;

// The buckets of the GPU physics world's hashed grid for `bodies` bodies: the next power of
// two from max(1024, 2 bodies) (render/src/physics/gpu_world.cpp; a test pins the two
// together). Below 512 bodies the table stays at 1024 buckets, so each body's lookup of
// its 27 neighbouring cells scans about 27 bodies / 1024 per body in the world: the step's
// cost per body grows with the count up to 512 bodies, then stays (the part_observation of
// a physics.gpu.* variant carries them as grid_buckets and bucket_load).
std::int64_t gpu_grid_buckets(std::int64_t bodies);

// The share of the spec's particles a particles.* variant keeps alive: 1 - its reduction
// (low 0.25, medium 0.5, high 0.75, very_high 1); 1 for any other variant.
double particle_share(std::string_view variant);

// What the scene layout estimates for a spec (scene::Features): `visible_objects` of the
// objects are in view (below 0: unknown, all of them), covering `object_pixels`; their
// shadow volumes cover `volume_pixels` and their extrusions run over `volume_span_px`; in
// the lights' cube maps they reach `cube_faces` faces and cover `cube_texels` texels (0
// when unknown).
struct LayoutWork {
  double visible_objects = -1;
  double object_pixels = 0;
  double volume_pixels = 0;
  double volume_span_px = 0;
  double cube_faces = 0;
  double cube_texels = 0;
};
LayoutWork layout_work(const scene::Features& f);

// A scene's features with every light shaded (no variant's settings applied yet); `mesh`
// is one object's mesh, `layout` what the layout puts where.
Observation scene_observation(int static_lights, int dynamic_lights, std::int64_t polygons,
                              int objects, int particles, std::int64_t pixels,
                              const scene::MeshProperties& mesh, const LayoutWork& layout = {});
// As above, the mesh found from the face count (mesh_for_row with no name).
Observation scene_observation(int static_lights, int dynamic_lights, std::int64_t polygons,
                              int objects, int particles, std::int64_t pixels);

// One object's mesh for a measured row: the built-in mesh `mesh` names, else the built-in
// with `faces_per_object` faces, else the OBJ file `mesh` when it can be read, else
// scene::estimated_mesh_properties.
scene::MeshProperties mesh_for_row(const std::string& mesh, std::int64_t faces_per_object);

// What `variant` (or "frame.base") works on in a frame of that scene; `illumination_low`:
// the frame has illumination low, so only the most important lights are shaded.
Observation part_observation(const Observation& scene, std::string_view variant,
                             bool illumination_low);

}  // namespace frameplan::model
