// scene::visible_objects (model/scene/features.h) estimates, from the spec alone, how many
// objects the scripted camera sees; the cost models use it to split a pass's triangles
// into those that reach the rasterizer and those clipped away. The grid itself is shared
// (scene::object_grid_offsets places the renderer's objects too); the camera, its field of
// view and the room's clamping are the renderer's own, so this test lays the scene out
// with the real SceneScript and projects every object's bounding sphere through the camera
// at frame 0 (the middle of the swing): the estimate, which counts an object straddling
// the view's edge by the share inside, must lie between the objects wholly in view and
// those that touch it.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

#include "frameplan/render/scene_script.h"
#include "frameplan/scene/features.h"

namespace frameplan::render {
namespace {

struct Seen {
  int wholly = 0;   // objects whose bounding sphere is inside the view
  int touched = 0;  // objects whose bounding sphere reaches into it
};

Seen count_in_view(const scene::SceneSpec& spec) {
  const SceneScript script(spec);
  const CameraState camera = script.camera(0);
  const float r = script.object_radius();
  const float tan_half = std::tan(glm::radians(camera.fov_deg) * 0.5f);
  const float aspect = static_cast<float>(spec.width) / static_cast<float>(spec.height);
  Seen seen;
  for (const ObjectInstance& o : script.objects()) {
    const glm::vec4 centre = camera.view * o.world_from_object[3];  // eye space, -z ahead
    const float depth = -centre.z;
    if (depth <= 0) continue;
    const float half_h = depth * tan_half, half_w = half_h * aspect;
    // The sphere against the view's side planes: its radius across each plane.
    const float rx = r / std::cos(std::atan(tan_half * aspect));
    const float ry = r / std::cos(std::atan(tan_half));
    const float x = std::fabs(centre.x), y = std::fabs(centre.y);
    if (x <= half_w - rx && y <= half_h - ry) ++seen.wholly;
    if (x <= half_w + rx && y <= half_h + ry) ++seen.touched;
  }
  return seen;
}

TEST(VisibleObjects, MatchesTheRenderedLayout) {
  for (int objects : {1, 5, 9, 25, 60, 125, 400}) {
    for (auto [w, h] : {std::pair{320, 180}, std::pair{640, 480}, std::pair{256, 256}}) {
      for (double distance : {12.0, 20.0, 40.0}) {
        scene::SceneSpec spec;
        spec.mesh = "car";
        spec.objects = objects;
        spec.width = w;
        spec.height = h;
        spec.caster_distance = distance;
        const Seen seen = count_in_view(spec);
        const double estimate = scene::visible_objects(spec);
        const std::string where = std::to_string(objects) + " objects, " + std::to_string(w) +
                                  "x" + std::to_string(h) + ", distance " + std::to_string(distance);
        // Within half an object of the rendered bounds (the room clamps a few positions).
        EXPECT_GE(estimate, seen.wholly - 0.5) << where << ": " << seen.wholly << " wholly in view";
        EXPECT_LE(estimate, seen.touched + 0.5) << where << ": " << seen.touched << " touch it";
        EXPECT_LE(estimate, objects) << where;
      }
    }
  }
}

TEST(VisibleObjects, OneObjectIsInViewAndAFixedCameraSeesEveryObject) {
  scene::SceneSpec spec;
  spec.mesh = "car";
  spec.objects = 1;
  EXPECT_DOUBLE_EQ(scene::visible_objects(spec), 1.0);
  spec.objects = 125;
  EXPECT_LT(scene::visible_objects(spec), 60.0);  // the grid runs far past the view
  spec.camera = scene::CameraSpec{};
  EXPECT_DOUBLE_EQ(scene::visible_objects(spec), 125.0);
  spec.objects = 0;
  EXPECT_DOUBLE_EQ(scene::visible_objects(spec), 0.0);
}

// The objects' covered pixels: each visible object's bounding disc, so one object at 20
// units in a 60-degree view covers pi (4 / (20 tan 30))^2 / 4 of the screen's height
// squared; twice the distance a quarter of it, twice the pixels twice as many.
TEST(VisibleObjects, CoveredPixelsScaleWithObjectsInViewDistanceAndResolution) {
  scene::SceneSpec spec;
  spec.mesh = "car";
  spec.objects = 1;
  spec.width = 320;
  spec.height = 180;
  const double one = scene::object_pixels(spec);
  const double expected = 3.14159265358979 * std::pow(4.0 / (20.0 * std::tan(glm::radians(30.0))), 2) *
                          180.0 * 180.0 / 4.0;
  EXPECT_NEAR(one, expected, 1e-6 * expected);
  spec.width = 640;
  spec.height = 360;
  EXPECT_NEAR(scene::object_pixels(spec), 4 * one, 1e-6 * one);
  spec.caster_distance = 40;
  EXPECT_NEAR(scene::object_pixels(spec), one, 1e-6 * one);
  spec.caster_distance = 20;
  spec.objects = 125;
  EXPECT_NEAR(scene::object_pixels(spec), 4 * one * scene::visible_objects(spec), 1e-6 * one);
  spec.objects = 0;
  EXPECT_EQ(scene::object_pixels(spec), 0.0);
}

}  // namespace
}  // namespace frameplan::render
