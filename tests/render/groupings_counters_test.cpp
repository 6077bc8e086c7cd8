// Quality groupings: a subsystem the spec does not name builds nothing, each
// named one builds what its level needs, counted in FrameStats::groupings; the light
// selection of illumination low; settings and variant validation.
#include <gtest/gtest.h>

#include <array>
#include <stdexcept>
#include <vector>

#include "frameplan/render/lighting/illumination.h"
#include "frameplan/render/platform.h"
#include "frameplan/render/renderer.h"
#include "groupings_scenes.h"

namespace frameplan::render {
namespace {

using scene::Subsystem;
using testing::grouping_scene;

FrameStats render_once(const scene::SceneSpec& spec, Image* image = nullptr,
                       RendererOptions options = {}) {
  std::unique_ptr<Platform> p = create_platform(PlatformKind::kOsmesa);
  options.check_errors = true;
  Renderer r(*p, spec, load_mesh(spec.mesh), options);
  FrameStats stats = r.render_frame(2);
  if (image != nullptr) *image = r.read_image();
  return stats;
}

double mean_luma(const Image& image) {
  double sum = 0;
  for (std::size_t i = 0; i + 3 < image.rgba.size(); i += 4) {
    sum += 0.299 * image.rgba[i] + 0.587 * image.rgba[i + 1] + 0.114 * image.rgba[i + 2];
  }
  return sum / (static_cast<double>(image.rgba.size()) / 4.0);
}

TEST(GroupingsCounters, NoGroupingBuildsNothing) {
  const FrameStats s = render_once(grouping_scene(Subsystem::kShading, ""));
  const GroupingCounters& g = s.groupings;
  EXPECT_EQ(g.programs, 0);
  EXPECT_EQ(g.textures, 0);
  EXPECT_EQ(g.cube_maps_allocated, 0);
  EXPECT_EQ(g.post_targets_allocated, 0);
  EXPECT_EQ(g.hdr_targets_allocated, 0);
  EXPECT_EQ(g.render_target_bytes, 0);
  EXPECT_EQ(g.passes, 0);
  EXPECT_EQ(g.lights_shaded, 0);
  EXPECT_EQ(s.reflection_ms, 0.0);
  EXPECT_EQ(s.post_ms, 0.0);
}

TEST(GroupingsCounters, AutoBuildsNothing) {
  scene::SceneSpec spec = grouping_scene(Subsystem::kPost, "");
  spec.effects[Subsystem::kPost] = scene::EffectChoice{true, ""};
  spec.effects[Subsystem::kReflection] = scene::EffectChoice{true, ""};
  const FrameStats s = render_once(spec);
  EXPECT_EQ(s.groupings.cube_maps_allocated, 0);
  EXPECT_EQ(s.groupings.post_targets_allocated, 0);
  EXPECT_EQ(s.groupings.programs, 0);
}

TEST(GroupingsCounters, ShadingBuildsNoCubeMapAndNoPostTargets) {
  for (const char* level : {"low", "medium", "high", "very_high"}) {
    SCOPED_TRACE(level);
    const FrameStats s = render_once(grouping_scene(Subsystem::kShading, level));
    EXPECT_EQ(s.groupings.cube_maps_allocated, 0);
    EXPECT_EQ(s.groupings.post_targets_allocated, 0);
    EXPECT_EQ(s.groupings.cube_faces_rendered_gpu, 0);
    EXPECT_GE(s.groupings.programs, 3);
    EXPECT_EQ(s.groupings.lights_shaded, 4);
  }
  // Light map in low and medium only; HDR target in very_high only.
  EXPECT_EQ(render_once(grouping_scene(Subsystem::kShading, "low")).groupings.textures, 3);
  EXPECT_EQ(render_once(grouping_scene(Subsystem::kShading, "high")).groupings.textures, 2);
  EXPECT_EQ(render_once(grouping_scene(Subsystem::kShading, "high")).groupings.hdr_targets_allocated, 0);
  EXPECT_EQ(render_once(grouping_scene(Subsystem::kShading, "very_high")).groupings.hdr_targets_allocated,
            1);
  // No render targets beyond the scene's own below high (no SSAO, no tone map).
  EXPECT_EQ(render_once(grouping_scene(Subsystem::kShading, "medium")).groupings.render_target_bytes, 0);
}

TEST(GroupingsCounters, ReflectionBuildsOneCubeMapAndNoPostTargets) {
  const FrameStats low = render_once(grouping_scene(Subsystem::kReflection, "low"));
  const FrameStats medium = render_once(grouping_scene(Subsystem::kReflection, "medium"));
  const FrameStats high = render_once(grouping_scene(Subsystem::kReflection, "high"));
  for (const FrameStats* s : {&low, &medium, &high}) {
    EXPECT_EQ(s->groupings.cube_maps_allocated, 1);
    EXPECT_EQ(s->groupings.post_targets_allocated, 0);
    EXPECT_EQ(s->groupings.hdr_targets_allocated, 0);
    EXPECT_GE(s->groupings.render_target_bytes, 6 * 128 * 128 * 4);
  }
  // Low: rendered once at setup, nothing per frame. Medium: six CPU faces uploaded, no
  // GPU face. High: six GPU faces.
  EXPECT_EQ(low.groupings.cube_faces_rendered_gpu, 0);
  EXPECT_EQ(low.groupings.cube_faces_uploaded, 0);
  EXPECT_EQ(medium.groupings.cube_faces_rendered_gpu, 0);
  EXPECT_EQ(medium.groupings.cube_faces_uploaded, 6);
  EXPECT_EQ(high.groupings.cube_faces_rendered_gpu, 6);
  EXPECT_EQ(high.groupings.cube_faces_uploaded, 0);
  EXPECT_GT(high.counters.draw_calls, low.counters.draw_calls);
}

TEST(GroupingsCounters, PostBuildsTargetsAndNoCubeMap) {
  const int expected_targets[3] = {3, 4, 4};  // output + 2 bloom [+ AO]
  const char* levels[3] = {"low", "medium", "high"};
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(levels[i]);
    const FrameStats s = render_once(grouping_scene(Subsystem::kPost, levels[i]));
    EXPECT_EQ(s.groupings.cube_maps_allocated, 0);
    EXPECT_EQ(s.groupings.post_targets_allocated, expected_targets[i]);
    EXPECT_GT(s.groupings.render_target_bytes, 160 * 90 * 8);
    EXPECT_GE(s.groupings.passes, 1 + 4 + 4);  // base, lights, bloom x3 + composite
  }
}

TEST(GroupingsCounters, IlluminationLowShadesOnlyTheMostImportantLights) {
  RendererOptions options;
  options.illumination.low_max_lights = 3;
  const FrameStats low = render_once(grouping_scene(Subsystem::kIllumination, "low", 0, 10), nullptr,
                                     options);
  EXPECT_EQ(low.groupings.lights_shaded, 3);
  int lit = 0;
  for (std::int64_t f : low.light_fragments) lit += f > 0 ? 1 : 0;
  EXPECT_LE(lit, 3);
  const FrameStats high = render_once(grouping_scene(Subsystem::kIllumination, "high", 0, 10));
  EXPECT_EQ(high.groupings.lights_shaded, 10);
  EXPECT_EQ(high.groupings.cube_maps_allocated, 0);
  EXPECT_EQ(high.groupings.post_targets_allocated, 0);
}

TEST(GroupingsCounters, EveryGroupingRendersAnImage) {
  const std::array<std::pair<Subsystem, const char*>, 12> all = {{
      {Subsystem::kShading, "low"},      {Subsystem::kShading, "medium"},
      {Subsystem::kShading, "high"},     {Subsystem::kShading, "very_high"},
      {Subsystem::kIllumination, "low"}, {Subsystem::kIllumination, "high"},
      {Subsystem::kReflection, "low"},   {Subsystem::kReflection, "medium"},
      {Subsystem::kReflection, "high"},  {Subsystem::kPost, "low"},
      {Subsystem::kPost, "medium"},      {Subsystem::kPost, "high"},
  }};
  for (const auto& [subsystem, level] : all) {
    SCOPED_TRACE(std::string(scene::subsystem_name(subsystem)) + "." + level);
    Image image;
    render_once(grouping_scene(subsystem, level), &image);
    ASSERT_EQ(image.width, 160);
    const double luma = mean_luma(image);
    EXPECT_GT(luma, 5.0);    // lit, not black
    EXPECT_LT(luma, 250.0);  // not blown out
  }
}

TEST(GroupingsCounters, UnknownVariantAndBadSettingsThrow) {
  std::unique_ptr<Platform> p = create_platform(PlatformKind::kOsmesa);
  const scene::SceneSpec bad = grouping_scene(Subsystem::kShading, "ultra");
  EXPECT_THROW(Renderer(*p, bad, load_mesh(bad.mesh)), std::invalid_argument);
  const scene::SceneSpec ok = grouping_scene(Subsystem::kShading, "low");
  RendererOptions options;
  options.shading.exposure = 0;
  EXPECT_THROW(Renderer(*p, ok, load_mesh(ok.mesh), options), std::invalid_argument);
  options = {};
  options.illumination.low_max_lights = 0;
  EXPECT_THROW(Renderer(*p, ok, load_mesh(ok.mesh), options), std::invalid_argument);
  options = {};
  options.reflection.cube_face_size = 4;
  EXPECT_THROW(Renderer(*p, ok, load_mesh(ok.mesh), options), std::invalid_argument);
  options = {};
  options.post.focus_distance = -1.0f;
  EXPECT_THROW(Renderer(*p, ok, load_mesh(ok.mesh), options), std::invalid_argument);
}

// Motion blur (an option of post): velocity from reprojecting the depth with the previous
// frame's camera. A fixed camera has zero velocity everywhere, so the image is the one
// without motion blur; the scripted camera moves, so it is not.
TEST(GroupingsCounters, MotionBlurFollowsTheCamera) {
  RendererOptions blur;
  blur.post.motion_blur = true;
  blur.post.displacement_px = 0;
  RendererOptions sharp = blur;
  sharp.post.motion_blur = false;
  scene::SceneSpec fixed = grouping_scene(Subsystem::kPost, "low");
  fixed.camera = scene::CameraSpec{{0, 0, -30}, {0, -5, 0}, 60};
  Image a, b;
  render_once(fixed, &a, blur);
  render_once(fixed, &b, sharp);
  EXPECT_LE(compare_images(a, b, 1).max_channel_diff, 1);
  const scene::SceneSpec moving = grouping_scene(Subsystem::kPost, "low");
  // Frame 2 of the scripted camera: it swings, so edges smear.
  render_once(moving, &a, blur);
  render_once(moving, &b, sharp);
  EXPECT_GT(compare_images(a, b, 1).differing_share, 0.001);
}

TEST(LightSelection, PicksTheMostImportantAtTheFocus) {
  std::vector<PointLight> lights(5);
  const float distances[5] = {30, 5, 50, 10, 5};
  for (int i = 0; i < 5; ++i) {
    lights[static_cast<std::size_t>(i)].position = glm::vec3(distances[i], 0, 0);
    lights[static_cast<std::size_t>(i)].range = 20;
  }
  lights[3].color = glm::vec3(4.0f);  // bright but farther than 1 and 4
  std::array<int, 5> out{};
  ASSERT_EQ(select_important_lights(lights, glm::vec3(0), 3, out), 3);
  // Importance: 3: 4 / 1.25 = 3.2; 1 and 4: 1 / 1.0625 (tie: lower index first).
  EXPECT_EQ(out[0], 3);
  EXPECT_EQ(out[1], 1);
  EXPECT_EQ(out[2], 4);
  EXPECT_EQ(select_important_lights(lights, glm::vec3(0), 10, out), 5);
  EXPECT_EQ(out[4], 2);  // the farthest last
  EXPECT_EQ(select_important_lights({}, glm::vec3(0), 3, out), 0);
  std::array<int, 2> small{};
  EXPECT_EQ(select_important_lights(lights, glm::vec3(0), 8, small), 2);
  EXPECT_EQ(small[0], 3);
}

}  // namespace
}  // namespace frameplan::render
