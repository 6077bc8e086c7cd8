// scene::visible_objects (model/scene/features.h) estimates, from the spec alone, how many
// objects the camera sees over its swing; the cost models use it to split a pass's
// triangles into those that reach triangle setup and those clipped away. The grid itself
// is shared (scene::object_grid_offsets places the renderer's objects too); the camera, its
// field of view and the room's clamping are the renderer's own, so this test lays the
// scene out with the real SceneScript and projects every object's bounding sphere through
// the camera at the same frames of the swing: the estimate, which counts an object
// straddling the view's edge by the share of its surface inside, must lie between the
// objects wholly in view and those that touch it.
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

// Averaged over the 8 frames evenly over the swing the estimate samples.
struct Seen {
  double wholly = 0;   // objects whose bounding sphere is inside the view
  double touched = 0;  // objects whose bounding sphere reaches into it
};

Seen count_in_view(const scene::SceneSpec& spec) {
  const SceneScript script(spec);
  const float r = script.object_radius();
  const float aspect = static_cast<float>(spec.width) / static_cast<float>(spec.height);
  constexpr int kFrames = 8;
  Seen seen;
  for (int f = 0; f < kFrames; ++f) {
    const CameraState camera = script.camera(f * scene::kCameraSwingPeriodFrames / kFrames);
    const float tan_half = std::tan(glm::radians(camera.fov_deg) * 0.5f);
    for (const ObjectInstance& o : script.objects()) {
      const glm::vec4 centre = camera.view * o.world_from_object[3];  // eye space, -z ahead
      const float depth = -centre.z;
      if (depth <= 0) continue;
      const float half_h = depth * tan_half, half_w = half_h * aspect;
      // The sphere against the view's side planes: its radius across each plane.
      const float rx = r / std::cos(std::atan(tan_half * aspect));
      const float ry = r / std::cos(std::atan(tan_half));
      const float x = std::fabs(centre.x), y = std::fabs(centre.y);
      if (x <= half_w - rx && y <= half_h - ry) seen.wholly += 1.0 / kFrames;
      if (x <= half_w + rx && y <= half_h + ry) seen.touched += 1.0 / kFrames;
    }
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
        // Float positions here, double there: a tenth of an object's slack at the edges.
        EXPECT_GE(estimate, seen.wholly - 0.1) << where << ": " << seen.wholly << " wholly in view";
        EXPECT_LE(estimate, seen.touched + 0.1) << where << ": " << seen.touched << " touch it";
        EXPECT_LE(estimate, objects) << where;
      }
    }
  }
}

TEST(VisibleObjects, OneObjectIsInViewAndAFixedCameraSeesWhatItFaces) {
  scene::SceneSpec spec;
  spec.mesh = "car";
  spec.objects = 1;
  EXPECT_DOUBLE_EQ(scene::visible_objects(spec), 1.0);
  spec.objects = 125;
  EXPECT_LT(scene::visible_objects(spec), 60.0);  // the grid runs far past the view
  // data/sweeps/objects_wide.json's camera stands back: all 25 wholly in view;
  // objects_offscreen.json's looks up and away: none.
  spec.objects = 25;
  spec.camera = scene::CameraSpec{{33.9, 11.86, 27.1}, {-7.53, -2.64, -6.03}, 60};
  EXPECT_DOUBLE_EQ(scene::visible_objects(spec), 25.0);
  EXPECT_DOUBLE_EQ(count_in_view(spec).wholly, 25.0);
  spec.camera = scene::CameraSpec{{7.53, 2.64, 6.03}, {9.53, 12.64, 7.03}, 60};
  EXPECT_DOUBLE_EQ(scene::visible_objects(spec), 0.0);
  EXPECT_DOUBLE_EQ(count_in_view(spec).touched, 0.0);
  spec.objects = 0;
  EXPECT_DOUBLE_EQ(scene::visible_objects(spec), 0.0);
}

// The objects' covered pixels: one object 20 units from the camera covers its sphere's
// image, a disc of radius tan(asin(4 / 20)) on the image plane at unit distance, whose
// height is 2 tan 30 degrees; twice the pixels twice as many; twice as far, a disc of
// radius tan(asin(4 / 40)).
TEST(VisibleObjects, CoveredPixelsScaleWithDistanceAndResolution) {
  auto disc_pixels = [](double distance, double height) {
    const double t = std::tan(std::asin(4.0 / distance)) / std::tan(glm::radians(30.0));
    return 3.14159265358979 * t * t / 4 * height * height;
  };
  scene::SceneSpec spec;
  spec.mesh = "car";
  spec.objects = 1;
  spec.width = 320;
  spec.height = 180;
  const double one = scene::object_pixels(spec);
  EXPECT_NEAR(one, disc_pixels(20, 180), 0.03 * one);
  spec.width = 640;
  spec.height = 360;
  EXPECT_NEAR(scene::object_pixels(spec), 4 * one, 1e-9 * one);  // the same rays
  spec.caster_distance = 40;
  EXPECT_NEAR(scene::object_pixels(spec), disc_pixels(40, 360), 0.03 * one);
  spec.objects = 0;
  EXPECT_EQ(scene::object_pixels(spec), 0.0);
}

}  // namespace
}  // namespace frameplan::render
