// Quality groupings' hard cases: HDR values up to 1e5 through the tone map,
// 0 and 65 lights, parallax at grazing angles, depth of field focused at the near
// plane, a reflective object touching the camera.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "frameplan/render/image_metrics.h"
#include "frameplan/render/platform.h"
#include "frameplan/render/renderer.h"
#include "groupings_scenes.h"

namespace frameplan::render {
namespace {

using scene::Subsystem;
using testing::grouping_scene;

struct Rendered {
  FrameStats stats;
  Image image;
  std::vector<float> scene;   // the scene target as floats
  std::vector<float> output;  // the float output (float_output only)
};

Rendered render(const scene::SceneSpec& spec, RendererOptions options = {}) {
  std::unique_ptr<Platform> p = create_platform(PlatformKind::kOsmesa);
  options.check_errors = true;
  Renderer r(*p, spec, load_mesh(spec.mesh), options);
  Rendered out;
  out.stats = r.render_frame(2);
  out.image = r.read_image();
  out.scene = r.read_scene_float();
  if (options.shading.float_output) out.output = r.read_float_output();
  return out;
}

int non_finite(const std::vector<float>& values) {
  int count = 0;
  for (float v : values) count += std::isfinite(v) ? 0 : 1;
  return count;
}

double mean_luma(const Image& image) {
  double sum = 0;
  for (std::size_t i = 0; i + 3 < image.rgba.size(); i += 4) {
    sum += 0.299 * image.rgba[i] + 0.587 * image.rgba[i + 1] + 0.114 * image.rgba[i + 2];
  }
  return sum / (static_cast<double>(image.rgba.size()) / 4.0);
}

// The thesis's "100 000 times brighter": lights scaled by 1e5 into the RGBA16F target,
// then tone mapped into an RGBA32F output that is read back whole.
TEST(GroupingsHardCases, HdrUpTo1e5GivesNoNanOrInfAfterToneMapping) {
  for (float intensity : {1.0f, 1.0e3f, 1.0e5f}) {
    SCOPED_TRACE(intensity);
    RendererOptions options;
    options.shading.light_intensity = intensity;
    options.shading.float_output = true;
    const Rendered r = render(grouping_scene(Subsystem::kShading, "very_high"), options);
    ASSERT_EQ(r.output.size(), 160u * 90u * 4u);
    EXPECT_EQ(non_finite(r.output), 0);
    float lo = 1, hi = 0;
    for (float v : r.output) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    EXPECT_GE(lo, 0.0f);
    EXPECT_LE(hi, 1.0f);
    EXPECT_EQ(non_finite(r.scene), 0);  // the lit shader clamps to what RGBA16F holds
    float scene_max = 0;
    for (float v : r.scene) scene_max = std::max(scene_max, v);
    if (intensity >= 1e5f) {
      EXPECT_GT(scene_max, 1000.0f);  // HDR values are kept, not clamped
    }
  }
  // With post-processing on top (bloom and halos add HDR values up again).
  RendererOptions options;
  options.shading.light_intensity = 1.0e5f;
  options.shading.float_output = true;
  scene::SceneSpec spec = grouping_scene(Subsystem::kShading, "very_high");
  spec.effects[Subsystem::kPost] = scene::EffectChoice{false, "high"};
  const Rendered r = render(spec, options);
  EXPECT_EQ(non_finite(r.output), 0);
}

TEST(GroupingsHardCases, ZeroAndSixtyFiveLights) {
  for (Subsystem s : {Subsystem::kShading, Subsystem::kIllumination, Subsystem::kReflection,
                      Subsystem::kPost}) {
    const char* top = s == Subsystem::kShading ? "very_high" : "high";
    for (int lights : {0, 65}) {
      SCOPED_TRACE(std::string(scene::subsystem_name(s)) + " lights " + std::to_string(lights));
      const Rendered r = render(grouping_scene(s, top, 0, lights));
      EXPECT_EQ(r.stats.groupings.lights_shaded, lights);
      EXPECT_EQ(non_finite(r.scene), 0);
      const double luma = mean_luma(r.image);
      EXPECT_GT(luma, lights == 0 ? 1.0 : 10.0);
      EXPECT_LT(luma, 254.0);
    }
  }
  const Rendered low = render(grouping_scene(Subsystem::kIllumination, "low", 0, 65));
  EXPECT_EQ(low.stats.groupings.lights_shaded, 8);  // the documented default N
  const Rendered none = render(grouping_scene(Subsystem::kIllumination, "low", 0, 0));
  EXPECT_EQ(none.stats.groupings.lights_shaded, 0);
}

// The camera skims a wall: parallax occlusion mapping at grazing view angles stays
// bounded (no NaN, no holes) and close to the same view without it.
TEST(GroupingsHardCases, ParallaxAtGrazingAngles) {
  auto grazing = [](const char* level) {
    scene::SceneSpec spec = grouping_scene(Subsystem::kShading, level, 2, 0);
    spec.objects = 1;
    spec.mesh_position = scene::Vec3{0, -40, 20};
    // 0.3 units above the floor (y = -50), looking far along it.
    spec.camera = scene::CameraSpec{{0, -49.7, -45}, {0, -49.9, 45}, 60};
    spec.light_positions = {{0, -30, 0}, {10, -40, 30}};
    return spec;
  };
  const Rendered pom = render(grazing("very_high"));
  const Rendered flat = render(grazing("high"));
  EXPECT_EQ(non_finite(pom.scene), 0);
  EXPECT_GT(mean_luma(pom.image), 5.0);
  // Tone mapping and parallax change the image, but not beyond recognition.
  EXPECT_GT(ssim(pom.image, flat.image), 0.3);
  int black = 0;
  for (std::size_t i = 0; i + 3 < pom.image.rgba.size(); i += 4) {
    black += pom.image.rgba[i] + pom.image.rgba[i + 1] + pom.image.rgba[i + 2] == 0 ? 1 : 0;
  }
  EXPECT_LT(black, 160 * 90 / 100);  // < 1% pure black pixels
}

TEST(GroupingsHardCases, DepthOfFieldFocusedAtTheNearPlane) {
  RendererOptions options;
  options.post.focus_distance = 0.1f;  // the camera's near plane
  const Rendered near_focus = render(grouping_scene(Subsystem::kPost, "high"), options);
  const Rendered medium = render(grouping_scene(Subsystem::kPost, "medium"));
  EXPECT_EQ(non_finite(near_focus.scene), 0);
  const double l_near = mean_luma(near_focus.image), l_medium = mean_luma(medium.image);
  EXPECT_GT(l_near, 5.0);
  // Everything is out of focus: blurred (not sharp like medium) but not darkened or
  // brightened by more than the halos add.
  EXPECT_LT(ssim(near_focus.image, medium.image), 0.98);
  EXPECT_NEAR(l_near, l_medium, 0.25 * l_medium + 10.0);
}

TEST(GroupingsHardCases, ReflectiveObjectTouchingTheCamera) {
  for (const char* level : {"low", "medium", "high"}) {
    SCOPED_TRACE(level);
    scene::SceneSpec spec = grouping_scene(Subsystem::kReflection, level);
    spec.camera = scene::CameraSpec{{0, 0, -30}, {0, 0, 0}, 60};
    RendererOptions options;
    options.reflection.radius = 3.0f;
    // The sphere's surface passes through the camera (centre 3 units ahead of it) and
    // then one that holds the camera inside.
    for (float ahead : {3.0f, 1.0f}) {
      options.reflection.centre = glm::vec3(0.0f, 0.0f, -30.0f + ahead);
      const Rendered r = render(spec, options);
      EXPECT_EQ(non_finite(r.scene), 0);
      const double luma = mean_luma(r.image);
      EXPECT_GT(luma, 3.0);
      EXPECT_LT(luma, 254.0);
    }
  }
}

}  // namespace
}  // namespace frameplan::render
