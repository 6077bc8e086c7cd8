// SceneLayout: where every object, light and the camera of the scripted scene are at each
// frame, as a pure function of the spec (seed included) and the frame index.
//
// One definition for the renderer (render/scene_script.h draws it) and the cost models
// (volume_coverage_per_light() below estimates the shadow volumes' fill from it). No GL: only
// GLM's vector types.
//
// - Object 0 sits at spec.mesh_position, or by default on the room's diagonal so that
//   the camera fits `caster_distance` away inside the room; the other copies are laid on
//   the grid of features.h (object_grid_offsets) in the plane facing the camera around
//   it, each turned by a seeded angle.
// - The scripted camera stays caster_distance (at least 1.2 mesh radii) from object 0
//   and swings +-15 degrees around it with a period of kCameraSwingPeriodFrames;
//   spec.camera fixes it.
// - Light i starts at spec.light_positions[i] when given, else at a seeded point in the
//   upper room; static lights stay, dynamic lights (the last spec.dynamic_lights ones)
//   circle their start on seeded paths, moving every frame. Light i's path depends on
//   the seed and the object count only, not on how many lights follow it.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "frameplan/scene/scene_spec.h"

namespace frameplan::scene {

// The scripted camera's swing period. Every animated quantity repeats within it or (the
// dynamic lights, 90-210 frames) has gone round at least once, so frames spread over one
// period sample the scene's whole animation.
inline constexpr int kCameraSwingPeriodFrames = 240;

struct ObjectPlacement {
  glm::vec3 position{0.0f};
  float yaw = 0;  // radians about +y
  glm::vec3 albedo{0.7f};
};

struct LightPath {
  glm::vec3 base{0.0f};
  glm::vec3 color{1.0f};
  bool dynamic = false;
  float radius = 0;
  float period_frames = 1;
  float phase = 0;
};

struct CameraPose {
  glm::vec3 position{0.0f};
  glm::vec3 target{0.0f, 0.0f, 1.0f};
  float fov_deg = 60.0f;
};

class SceneLayout {
 public:
  explicit SceneLayout(const SceneSpec& spec);

  float room_size() const { return room_size_; }
  float object_radius() const { return object_radius_; }  // kObjectRadiusShare x room
  float light_range() const { return light_range_; }
  float aspect() const { return aspect_; }
  bool camera_scripted() const { return camera_scripted_; }
  const std::vector<ObjectPlacement>& objects() const { return objects_; }
  const std::vector<LightPath>& light_paths() const { return lights_; }

  CameraPose camera(std::int64_t frame) const;
  glm::vec3 light_position(std::size_t light, std::int64_t frame) const;

 private:
  float aspect_;
  float room_size_;
  float object_radius_;
  float light_range_;
  bool camera_scripted_;
  CameraSpec fixed_camera_;
  glm::vec3 mesh_position_{0.0f};
  glm::vec3 camera_offset_{0.0f};  // from object 0 to the camera at frame 0
  std::vector<ObjectPlacement> objects_;
  std::vector<LightPath> lights_;
};

// What light i's shadow volumes put on the screen, over every caster, averaged over the
// frames of one camera swing. A stencil-volume technique rasterizes every volume face with
// depth clamp and no culling, so each face costs whether or not it ends up casting shadow:
// - `fill`: the screen share (in screens: 1 = every pixel once) the faces cover, each
//   covered pixel a depth and stencil test;
// - `span_px`: the screen length, in pixels, the casters' extrusions run over (from each
//   caster's centre away from the light to where it leaves the screen, or to its vanishing
//   point). Each silhouette edge extrudes to a quad that long and all but zero wide, and
//   a rasterizer walks such a sliver block by block along its length whatever the pixels
//   it covers: times the silhouette edges, the slivers' traversal.
//   Measured (depth_fail, 125 tigers at 320x180, one static light at each of the first
//   eight seeded places), the shadow pass's time varied severalfold in the order of the
//   spans, not of the fills.
//
// Each caster is its bounding sphere (radius object_radius()): its volume is the cone from
// the light tangent to it, from the tangent circle to infinity. The fill is estimated by
// casting a grid of view rays (32 x 18) at 8 frames evenly over the swing and counting, per
// ray, the cone's side crossings in front of the camera, one for the lit cap when the ray
// meets the sphere, and one for the dark cap at infinity when the ray runs inside the
// cone; the span is exact for the centre's extrusion at the same frames. The mesh's own
// silhouette is smaller than its sphere's by a factor of the mesh, which the cost models'
// coefficients carry.
//
// Lights placed by spec.light_positions are always cast, and the first
// kVolumeFillExactLights seeded lights after them; a seeded light past those is an
// independent draw of the same placement and takes their mean, so a scene with hundreds
// of lights costs no more than 32. Past kVolumeFillCastObjects casters the fill is cast
// for that many, evenly over the layout's list, and scaled to all of them (the span past
// kVolumeSpanCastObjects), so a plan searching up to a million objects stays quick.
// Memoised per layout (thread-safe): the fit asks for the same layouts over and over.
//
// The same pass over the layout also gives what the light's cube map (shadow_map and
// chan_durand: six faces of kCubeMapSize^2 texels, every caster drawn into every face, both
// sides of its triangles) gets from the casters, each again its bounding sphere:
// - `cube_faces`: the faces whose 90-degree frustum the sphere reaches, summed over the
//   casters. In the other faces the caster's triangles are clipped away after their
//   vertices are shaded; in these every triangle is set up.
// - `cube_texels`: the texels the spheres' discs cover, from their solid angle and the
//   face's texel density in their direction ((size / 2)^2 (1 + u^2 + v^2)^(3/2) per
//   steradian at face coordinates u, v), at most the whole map.
// Both are exact for every caster up to kVolumeSpanCastObjects, averaged over the frames.
struct VolumeCoverage {
  double fill = 0;
  double span_px = 0;
  double cube_faces = 0;
  double cube_texels = 0;
  bool operator==(const VolumeCoverage&) const = default;
};
// render::ShadowSettings::shadow_map_size's default, which the frame harness
// keeps (a test pins the two together).
inline constexpr int kCubeMapSize = 512;
inline constexpr int kVolumeFillExactLights = 32;
inline constexpr std::size_t kVolumeFillCastObjects = 256;
inline constexpr std::size_t kVolumeSpanCastObjects = 8192;
std::vector<VolumeCoverage> volume_coverage_per_light(const SceneSpec& spec);
// One light's, at that resolution, the fill cast for at most `fill_casters` casters
// (scaled to all of them); volume_coverage_per_light's step.
VolumeCoverage volume_coverage(const SceneLayout& layout, std::size_t light, int width_px,
                               int height_px, std::size_t fill_casters = kVolumeFillCastObjects);

// What the objects put on the camera's screen, averaged over the frames of one camera swing
// (the fixed camera's one view when spec.camera is set), each object its bounding sphere:
// - `in_view`: the objects in view, each by the share of its sphere's surface between the
//   view's four side planes (a plane at height h over the centre leaves (1 + h / r) / 2 of
//   it inside: a cap's area is linear in its height). It is the share of its triangles
//   that survive clipping and reach triangle setup: llvmpipe clips without a guard band,
//   and a triangle wholly outside a side plane is dropped after its vertices are shaded.
// - `sphere_screens`: the screens (1 = every pixel once) the spheres' images cover, a
//   pixel counted again for every sphere over it, cast with a grid of kViewRaysAcross x
//   kViewRaysDown view rays spread evenly over the screen (an off-axis sphere's image is
//   an ellipse, larger than the disc on the axis).
// At the same 8 frames as the shadow volumes' fill; past kVolumeSpanCastObjects objects an
// even sample over the layout's list, weighted, as for the volumes' span.
inline constexpr int kViewRaysAcross = 160;
inline constexpr int kViewRaysDown = 90;
struct ViewCoverage {
  double in_view = 0;
  double sphere_screens = 0;
  bool operator==(const ViewCoverage&) const = default;
};
ViewCoverage view_coverage(const SceneLayout& layout,
                           std::size_t cast_objects = kVolumeSpanCastObjects);
// The spec's, memoised (thread-safe) on what the objects' places and the camera depend on.
ViewCoverage view_coverage_of(const SceneSpec& spec);

}  // namespace frameplan::scene
