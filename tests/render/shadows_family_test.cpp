// Every shadow algorithm on the generated family of hard placements (shadow_family.h),
// judged on the shadow itself (shadows/accuracy.h): per light, over the pixels that face
// it, the IoU and recall of the drawn shadow against the CPU ray-cast reference.
//
// Bounds, per algorithm, by the size of the reference shadow (counted pixels; a small
// shadow is mostly edge, and its edge pixels are where a rasterised algorithm and a ray
// cast through pixel centres may disagree), IoU then recall, from 2,000 pixels / from 200:
// - the exact volume algorithms (depth_fail, octree_sse, chan_durand): IoU 0.95 / 0.85,
//   recall 0.95 / 0.90. Their volumes are the casters' own silhouettes, so only
//   rasterisation at the shadow's edge separates them from the reference.
// - shadow_map: IoU 0.85 / 0.75, recall 0.95 / 0.90. Its edges are placed to a map texel
//   as it lands on the receiver, several pixels where the light is far or grazing; the
//   maps fitted to the casters keep that texel small.
// - mccool: IoU 0.80 / 0.70, recall 0.90 / 0.85. Its rebuilt volume is its depth map's
//   test as geometry, at a quarter of shadow_map's texels per edge (128 against 512).
// - thakur: IoU 0.80 / 0.70, recall 0.95 / 0.90. Its spans place edges to within half a
//   table cell (the table fitted to the casters like the maps), and a span keeps its far
//   end's distance, so a receiver closer to the caster than the caster's depth is lit.
// Each case and light prints one `family-row` line (family, case, variant, light,
// reference pixels, recall, precision, IoU), and each family a summary per algorithm.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "frameplan/render/shadows/accuracy.h"
#include "frameplan/render/shadows/factory.h"
#include "shadow_family.h"

namespace frameplan::render {
namespace {

using testing::FamilyCase;

struct Bounds2 {
  double iou_large, recall_large;  // reference shadow >= kLarge pixels
  double iou_small, recall_small;  // reference shadow >= kSmall pixels
};

constexpr std::int64_t kLarge = 2000;
constexpr std::int64_t kSmall = 200;

Bounds2 bounds_for(std::string_view variant) {
  if (variant == "shadow_map") return {0.85, 0.95, 0.75, 0.90};
  if (variant == "mccool") return {0.80, 0.90, 0.70, 0.85};
  if (variant == "thakur") return {0.80, 0.95, 0.70, 0.90};
  return {0.95, 0.95, 0.85, 0.90};  // depth_fail, octree_sse, chan_durand
}

struct Summary {
  std::vector<double> iou, recall;
};

void run_family(const char* family, const std::vector<FamilyCase>& cases) {
  std::map<std::string, Summary> summary;
  int judged = 0;
  for (const FamilyCase& c : cases) {
    for (std::string_view v : implemented_shadow_variants()) {
      AccuracyOptions options;
      options.timed_frames = 0;

      const ShadowAccuracy a = measure_shadow_accuracy(c.spec, v, options);
      const Bounds2 b = bounds_for(v);
      for (std::size_t l = 0; l < a.lights.size(); ++l) {
        const ShadowConfusion& s = a.lights[l].shadow;
        const std::int64_t ref = s.reference_shadowed();
        std::printf("family-row,%s,%s,%s,%zu,%lld,%.4f,%.4f,%.4f\n", family, c.name.c_str(),
                    std::string(v).c_str(), l, static_cast<long long>(ref), s.recall(),
                    s.precision(), s.iou());
        if (ref < kSmall) continue;
        ++judged;
        summary[std::string(v)].iou.push_back(s.iou());
        summary[std::string(v)].recall.push_back(s.recall());
        const bool large = ref >= kLarge;
        EXPECT_GE(s.iou(), large ? b.iou_large : b.iou_small)
            << family << " " << c.name << " " << v << " light " << l << ": " << ref
            << " reference pixels, recall " << s.recall() << ", precision " << s.precision();
        EXPECT_GE(s.recall(), large ? b.recall_large : b.recall_small)
            << family << " " << c.name << " " << v << " light " << l << ": " << ref
            << " reference pixels, IoU " << s.iou();
      }
    }
  }
  // The family really has shadows to judge.
  EXPECT_GT(judged, 0) << family;
  for (auto& [variant, s] : summary) {
    std::sort(s.iou.begin(), s.iou.end());
    std::sort(s.recall.begin(), s.recall.end());
    std::printf("family-summary,%s,%s,%zu lights,IoU median %.4f worst %.4f,recall median %.4f worst %.4f\n",
                family, variant.c_str(), s.iou.size(), s.iou[s.iou.size() / 2], s.iou.front(),
                s.recall[s.recall.size() / 2], s.recall.front());
  }
}

TEST(ShadowFamily, LightDistance) { run_family("distance", testing::distance_family()); }
TEST(ShadowFamily, LightElevation) { run_family("elevation", testing::elevation_family()); }
TEST(ShadowFamily, EyeInsideVolume) { run_family("eye_inside", testing::eye_inside_family()); }
TEST(ShadowFamily, NearPlaneCrossesVolume) { run_family("near_plane", testing::near_plane_family()); }
TEST(ShadowFamily, CasterTouchesReceiver) { run_family("touching", testing::touching_family()); }
TEST(ShadowFamily, OneToSixtyFourCasters) { run_family("casters", testing::casters_family()); }
TEST(ShadowFamily, LightsInRoomCorners) { run_family("room_corners", testing::room_corners_family()); }
TEST(ShadowFamily, LightInsideCasterBox) { run_family("inside_box", testing::inside_box_family()); }

}  // namespace
}  // namespace frameplan::render
