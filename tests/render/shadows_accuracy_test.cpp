// Accuracy of every shadow algorithm against the CPU ray-cast reference
// (shadows/accuracy.h) on the reference scenes, as the share of all pixels whose
// lit/shadowed state differs, per light: depth_fail, octree_sse and chan_durand within
// 0.5%; shadow_map and thakur pinned at the volumes' 0.5% (their misses lie within a map
// texel or half a table cell of the shadow's edge, false lit and false shadowed alike);
// mccool at 2% (its rebuilt volume is its depth map's test, at a quarter of shadow_map's
// texels per edge). The shadow itself (recall, IoU) is judged on the generated family in
// shadows_family_test.cpp.
#include <gtest/gtest.h>

#include <cstdio>

#include "frameplan/render/shadows/accuracy.h"
#include "frameplan/render/shadows/factory.h"
#include "shadow_scenes.h"

namespace frameplan::render {
namespace {

using testing::shadow_scene;

struct Case {
  const char* variant;
  const char* mesh;
  double max_share;  // per light
};

class ShadowAccuracyTest : public ::testing::TestWithParam<Case> {};

TEST_P(ShadowAccuracyTest, WithinBoundOfTheReference) {
  const Case c = GetParam();
  AccuracyOptions options;
  options.timed_frames = 0;
  const ShadowAccuracy a = measure_shadow_accuracy(shadow_scene(c.mesh, 1, 1), c.variant, options);
  ASSERT_EQ(a.lights.size(), 2u);
  for (std::size_t l = 0; l < a.lights.size(); ++l) {
    const LightAccuracy& la = a.lights[l];
    std::printf("%s %s light %zu: %lld/%lld mismatched (%.4f%%; %lld false lit, %lld false shadowed), %lld shadowed in the reference\n",
                c.variant, c.mesh, l, static_cast<long long>(la.mismatched),
                static_cast<long long>(la.pixels), 100.0 * la.mismatch_share(),
                static_cast<long long>(la.false_lit), static_cast<long long>(la.false_shadowed),
                static_cast<long long>(la.reference_shadowed));
    EXPECT_EQ(la.pixels, 160 * 90);
    // The scene really has shadows to get right.
    if (l == 0) {
      EXPECT_GT(la.reference_shadowed, 1000);
    }
    EXPECT_LE(la.mismatch_share(), c.max_share) << c.variant << " " << c.mesh << " light " << l;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Reference, ShadowAccuracyTest,
    ::testing::Values(Case{"depth_fail", "car", 0.005}, Case{"depth_fail", "tiger", 0.005},
                      Case{"depth_fail", "shapes", 0.005}, Case{"octree_sse", "car", 0.005},
                      Case{"octree_sse", "tiger", 0.005}, Case{"chan_durand", "car", 0.005},
                      Case{"chan_durand", "tiger", 0.005}, Case{"shadow_map", "car", 0.005}, Case{"mccool", "car", 0.02},
                      Case{"mccool", "tiger", 0.02},
                      Case{"shadow_map", "tiger", 0.005}, Case{"thakur", "car", 0.005},
                      Case{"thakur", "tiger", 0.005}),
    [](const ::testing::TestParamInfo<Case>& info) {
      return std::string(info.param.variant) + "_" + info.param.mesh;
    });

// shadow_map with PCF (4 taps, majority): the bound it reaches (measured 0.1-0.3%), and
// it changes which pixels are shadowed (the filter is really applied).
TEST(ShadowAccuracy, ShadowMapWithPcf) {
  AccuracyOptions options;
  options.timed_frames = 0;
  options.settings.pcf = true;
  options.settings.shadow_map_size = 256;
  const ShadowAccuracy pcf = measure_shadow_accuracy(shadow_scene("car", 1, 1), "shadow_map", options);
  options.settings.pcf = false;
  const ShadowAccuracy plain = measure_shadow_accuracy(shadow_scene("car", 1, 1), "shadow_map", options);
  std::printf("shadow_map 256^2: %.4f%% with PCF, %.4f%% without\n", 100 * pcf.mismatch_share,
              100 * plain.mismatch_share);
  EXPECT_LE(pcf.max_light_share, 0.006);
  EXPECT_NE(pcf.lights[0].mismatched + 1000 * pcf.lights[0].false_lit,
            plain.lights[0].mismatched + 1000 * plain.lights[0].false_lit);
}

TEST(ShadowAccuracy, NoneMismatchesExactlyTheShadowedPixels) {
  AccuracyOptions options;
  options.timed_frames = 0;
  const ShadowAccuracy a = measure_shadow_accuracy(shadow_scene("car", 1, 0), "none", options);
  ASSERT_EQ(a.lights.size(), 1u);
  EXPECT_EQ(a.lights[0].mismatched, a.lights[0].reference_shadowed);
  EXPECT_EQ(a.lights[0].false_shadowed, 0);
  EXPECT_GT(a.lights[0].mismatched, 1000);
}

TEST(ShadowAccuracy, UnknownVariantIsNamed) {
  try {
    measure_shadow_accuracy(shadow_scene(), "soft_shadows");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("soft_shadows"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace frameplan::render
