#include "frameplan/model/work_features.h"

#include "frameplan/scene/features.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace frameplan::model {
namespace {

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

}  // namespace

double particle_share(std::string_view variant) {
  if (!starts_with(variant, "particles.")) return 1.0;
  if (ends_with(variant, ".low")) return 0.25;
  if (ends_with(variant, ".medium")) return 0.5;
  if (ends_with(variant, ".high") && !ends_with(variant, ".very_high")) return 0.75;
  return 1.0;
}

scene::MeshProperties mesh_for_row(const std::string& mesh, std::int64_t faces_per_object) {
  if (const scene::MeshProperties* m = scene::find_builtin_mesh_properties(mesh)) return *m;
  for (const scene::BuiltinMeshProperties& b : scene::builtin_mesh_properties()) {
    if (b.properties.faces == faces_per_object) return b.properties;
  }
  if (!mesh.empty()) {
    try {
      scene::MeshProperties p = scene::obj_mesh_properties(mesh);
      if (p.faces == faces_per_object) return p;
    } catch (const std::invalid_argument&) {
      // Not readable here (the row was measured elsewhere): estimated below.
    }
  }
  return scene::estimated_mesh_properties(faces_per_object);
}

std::int64_t gpu_grid_buckets(std::int64_t bodies) {
  std::int64_t b = 1;
  const std::int64_t want = std::max<std::int64_t>(1024, 2 * std::max<std::int64_t>(bodies, 0));
  while (b < want) b <<= 1;
  return b;
}

LayoutWork layout_work(const scene::Features& f) {
  return {f.visible_objects, f.object_pixels, f.volume_pixels,
          f.volume_span_px,  f.cube_faces,    f.cube_texels};
}

Observation scene_observation(int static_lights, int dynamic_lights, std::int64_t polygons,
                              int objects, int particles, std::int64_t pixels) {
  return scene_observation(static_lights, dynamic_lights, polygons, objects, particles, pixels,
                           mesh_for_row("", objects > 0 ? polygons / objects : polygons));
}

Observation scene_observation(int static_lights, int dynamic_lights, std::int64_t polygons,
                              int objects, int particles, std::int64_t pixels,
                              const scene::MeshProperties& mesh, const LayoutWork& layout) {
  Observation o;
  o[Feature::kStaticLights] = static_lights;
  o[Feature::kDynamicLights] = dynamic_lights;
  o[Feature::kLights] = static_lights + dynamic_lights;
  o[Feature::kSceneLights] = static_lights + dynamic_lights;
  o[Feature::kPolygons] = static_cast<double>(polygons);
  o[Feature::kObjects] = objects;
  o[Feature::kParticles] = particles;
  o[Feature::kPixels] = static_cast<double>(pixels);
  o[Feature::kSilhouette] =
      polygons > 0 && objects > 0 ? std::sqrt(static_cast<double>(polygons) * objects) : 0.0;
  o[Feature::kSerial] = 1;
  o[Feature::kParallel] = 0;
  o[Feature::kVolumeTriangles] = mesh.volume_triangles * objects;
  o[Feature::kSilhouetteEdges] = mesh.silhouette_edges * objects;
  o[Feature::kSideLength] = mesh.side_length * objects;
  o[Feature::kRasterTriangles] = mesh.raster_triangles * objects;
  const double in_view = layout.visible_objects < 0
                              ? objects
                              : std::min<double>(layout.visible_objects, objects);
  o[Feature::kVisibleTriangles] = mesh.raster_triangles * in_view;
  o[Feature::kVertices] = static_cast<double>(mesh.vertices) * objects;
  o[Feature::kVisibleVolumeTriangles] = mesh.volume_triangles * in_view;
  o[Feature::kObjectPixels] = std::max(layout.object_pixels, 0.0);
  o[Feature::kObjectFill] = std::max(layout.object_pixels, 0.0) * mesh.projected_share;
  o[Feature::kVolumePixels] = std::max(layout.volume_pixels, 0.0);
  o[Feature::kVolumeSpan] = mesh.silhouette_edges * std::max(layout.volume_span_px, 0.0);
  o[Feature::kVolumeSideSpan] = mesh.side_length * std::max(layout.volume_span_px, 0.0);
  o[Feature::kCubeTriangles] = static_cast<double>(mesh.faces) * std::max(layout.cube_faces, 0.0);
  o[Feature::kCubeTexels] = mesh.projected_share * std::max(layout.cube_texels, 0.0);
  o[Feature::kEdgePixels] = std::sqrt(o[Feature::kVisibleTriangles] * o[Feature::kObjectFill]);
  o[Feature::kCubeEdgeTexels] = std::sqrt(o[Feature::kCubeTriangles] * o[Feature::kCubeTexels]);
  return o;
}

Observation part_observation(const Observation& scene, std::string_view variant,
                             bool illumination_low) {
  Observation o = scene;
  const double lights = scene[Feature::kLights];
  if (illumination_low && lights > kIlluminationLowMaxLights) {
    const double shaded = kIlluminationLowMaxLights;
    o[Feature::kLights] = shaded;
    o[Feature::kDynamicLights] = scene[Feature::kDynamicLights] * shaded / lights;
    o[Feature::kStaticLights] = scene[Feature::kStaticLights] * shaded / lights;
    o[Feature::kVolumePixels] = scene[Feature::kVolumePixels] * shaded / lights;
    o[Feature::kVolumeSpan] = scene[Feature::kVolumeSpan] * shaded / lights;
    o[Feature::kVolumeSideSpan] = scene[Feature::kVolumeSideSpan] * shaded / lights;
    o[Feature::kCubeTriangles] = scene[Feature::kCubeTriangles] * shaded / lights;
    o[Feature::kCubeTexels] = scene[Feature::kCubeTexels] * shaded / lights;
    o[Feature::kCubeEdgeTexels] = scene[Feature::kCubeEdgeTexels] * shaded / lights;
  }
  bool parallel = false;
  if (starts_with(variant, "physics.cpu.")) {
    parallel = scene[Feature::kObjects] >= kPhysicsParallelMinBodies;
  } else if (starts_with(variant, "particles.cpu.")) {
    // The live count is whole particles: the emitter's burst and cap are rounded.
    parallel = std::round(scene[Feature::kParticles] * particle_share(variant)) >=
               kParticlesParallelMinLive;
  }
  o[Feature::kSerial] = parallel ? 0 : 1;
  o[Feature::kParallel] = parallel ? 1 : 0;
  o[Feature::kGridBuckets] = 0;
  o[Feature::kBucketLoad] = 0;
  if (starts_with(variant, "physics.gpu.")) {
    const double bodies = std::max(scene[Feature::kObjects], 0.0);
    const double buckets =
        static_cast<double>(gpu_grid_buckets(static_cast<std::int64_t>(std::llround(bodies))));
    o[Feature::kGridBuckets] = buckets;
    o[Feature::kBucketLoad] = bodies * bodies / buckets;
  }
  return o;
}

}  // namespace frameplan::model
