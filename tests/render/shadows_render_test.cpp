// The shadow algorithms inside the frame: golden images per algorithm, run_scene using
// the factory, no shadow resources without shadows, OSMesa and EGL agreeing.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "frameplan/render/platform.h"
#include "frameplan/render/renderer.h"
#include "frameplan/render/run.h"
#include "frameplan/render/shadows/factory.h"
#include "frameplan/scene/scene_json.h"
#include "golden_check.h"
#include "shadow_scenes.h"

namespace frameplan::render {
namespace {

using testing::shadow_scene;

const std::string kGoldenDir = std::string(FRAMEPLAN_SOURCE_DIR) + "/data/golden/shadows/";

scene::SceneSpec with_shadows(scene::SceneSpec spec, const char* variant) {
  spec.effects[scene::Subsystem::kShadows] = scene::EffectChoice{false, variant};
  return spec;
}

RunOptions one_frame(PlatformKind platform = PlatformKind::kOsmesa) {
  RunOptions o;
  o.platform = platform;
  o.frames = 1;
  o.warmup = 2;  // the image is frame 2, as scripts/regenerate_goldens.sh renders it
  o.check_errors = true;
  return o;
}

// data/golden/shadows/<variant>.scene.json (effects.shadows = the variant) against
// <variant>.png within <variant>.tolerance.json; scripts/regenerate_goldens.sh rewrites
// the images on purpose.
class ShadowGolden : public ::testing::TestWithParam<const char*> {};

TEST_P(ShadowGolden, MatchesWithinTolerance) {
  const RunSummary s = testing::expect_matches_golden(kGoldenDir, GetParam(), "shadows");
  EXPECT_EQ(s.shadow_technique, GetParam());
}

INSTANTIATE_TEST_SUITE_P(Shadows, ShadowGolden,
                         ::testing::Values("depth_fail", "shadow_map", "mccool", "chan_durand",
                                           "octree_sse", "thakur"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           return std::string(info.param);
                         });

TEST(ShadowRun, RunSceneRendersTheSpecsShadowVariant) {
  const RunSummary plain = run_scene(shadow_scene(), one_frame());
  for (const char* v : {"depth_fail", "shadow_map", "mccool", "chan_durand", "octree_sse"}) {
    const RunSummary s = run_scene(with_shadows(shadow_scene(), v), one_frame());
    EXPECT_EQ(s.shadow_technique, v);
    EXPECT_TRUE(s.shadow_note.empty());
    EXPECT_GT(s.counters.shadow_draw_calls, 0) << v;
    // Shadows take light away: fewer lit fragments than without them.
    EXPECT_LT(s.counters.fragments_lighting, plain.counters.fragments_lighting) << v;
    EXPECT_NE(s.image.rgba, plain.image.rgba) << v;
  }
}

TEST(ShadowRun, AutoRendersWithoutShadowsAndSaysSo) {
  scene::SceneSpec spec = shadow_scene();
  spec.effects[scene::Subsystem::kShadows] = scene::EffectChoice{true, ""};
  const RunSummary s = run_scene(spec, one_frame());
  EXPECT_EQ(s.shadow_technique, "none");
  EXPECT_NE(s.shadow_note.find("auto"), std::string::npos) << s.shadow_note;
  EXPECT_EQ(s.counters.shadow_draw_calls, 0);
  EXPECT_EQ(s.image.rgba, run_scene(shadow_scene(), one_frame()).image.rgba);
}

// Simulate only what the scene calls for: no shadows named, no shadow work, and the frame
// is exactly the renderer's passes (2 draw calls per pass, 1 + lights passes).
TEST(ShadowRun, SpecWithoutShadowsBuildsNoShadowResources) {
  for (scene::SceneSpec spec : {shadow_scene(), with_shadows(shadow_scene(), "none")}) {
    const RunSummary s = run_scene(spec, one_frame());
    EXPECT_EQ(s.shadow_technique, "none");
    EXPECT_EQ(s.counters.shadow_draw_calls, 0);
    EXPECT_EQ(s.counters.silhouette_edges, 0);
    EXPECT_EQ(s.counters.shadow_volume_triangles, 0);
    EXPECT_EQ(s.counters.draw_calls, 2 * (1 + spec.lights()));
  }
}

// octree_sse's scalar silhouette path (ShadowSettings::sse2 = false) renders the same
// frame as its SSE2 path, for static and dynamic lights.
TEST(ShadowRun, OctreeSseScalarAndSse2RenderTheSameFrame) {
  const scene::SceneSpec spec = shadow_scene("shapes", 2, 2);
  const Mesh mesh = load_mesh(spec.mesh);
  std::unique_ptr<Platform> p = create_platform(PlatformKind::kOsmesa);
  std::vector<std::uint8_t> images[2];
  std::int64_t edges[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    ShadowSettings settings;
    settings.sse2 = k == 1;
    auto technique = make_shadow_technique("octree_sse", settings);
    Renderer r(*p, spec, mesh);
    r.set_shadow_technique(technique.get());
    r.render_frame(1);
    edges[k] = r.render_frame(4).counters.silhouette_edges;
    images[k] = r.read_image().rgba;
    p->make_current();
  }
  EXPECT_GT(edges[0], 0);
  EXPECT_EQ(edges[0], edges[1]);
  EXPECT_EQ(images[0], images[1]);
}

TEST(ShadowRun, OsmesaAndEglGiveTheSameShadowedImage) {
  for (const char* v : {"depth_fail", "shadow_map"}) {
    const scene::SceneSpec spec = with_shadows(shadow_scene(), v);
    const RunSummary a = run_scene(spec, one_frame(PlatformKind::kOsmesa));
    const RunSummary b = run_scene(spec, one_frame(PlatformKind::kEgl));
    const ImageDiff d = compare_images(a.image, b.image, 2);
    ASSERT_TRUE(d.same_size);
    // Both are llvmpipe here; elsewhere rasterisation may differ at shadow edges.
    EXPECT_LE(d.differing_share, 0.01) << v;
    EXPECT_EQ(a.counters.shadow_volume_triangles, b.counters.shadow_volume_triangles) << v;
  }
}

}  // namespace
}  // namespace frameplan::render
