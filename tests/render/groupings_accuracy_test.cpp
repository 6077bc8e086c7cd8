// What accuracy costs in time: measure_grouping_accuracy compares each
// grouping with its subsystem's highest (PSNR, SSIM) beside the frame time.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "frameplan/render/shading/grouping_accuracy.h"
#include "groupings_scenes.h"

namespace frameplan::render {
namespace {

using scene::Subsystem;

GroupingAccuracyOptions quick() {
  GroupingAccuracyOptions o;
  o.frame = 2;
  o.timed_frames = 2;
  return o;
}

TEST(GroupingAccuracy, EveryGroupingAgainstTheHighest) {
  const scene::SceneSpec spec = testing::grouping_scene(Subsystem::kReflection, "");
  const std::vector<GroupingAccuracy> r =
      measure_grouping_accuracy(spec, Subsystem::kReflection, {}, quick());
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].variant, "low");
  EXPECT_EQ(r[1].variant, "medium");
  EXPECT_EQ(r[2].variant, "high");
  EXPECT_TRUE(r[2].reference);
  EXPECT_TRUE(std::isinf(r[2].psnr_db));
  EXPECT_DOUBLE_EQ(r[2].ssim, 1.0);
  for (int i = 0; i < 2; ++i) {
    EXPECT_FALSE(r[static_cast<std::size_t>(i)].reference);
    EXPECT_TRUE(std::isfinite(r[static_cast<std::size_t>(i)].psnr_db));
    EXPECT_GT(r[static_cast<std::size_t>(i)].psnr_db, 15.0);  // the same scene, one sphere differs
    EXPECT_LT(r[static_cast<std::size_t>(i)].ssim, 1.0);
    EXPECT_GT(r[static_cast<std::size_t>(i)].frame_ms.median, 0.0);
  }
  // The CPU cube map (medium) matches the GPU static one (low) closely: the same scene
  // and lights seen from the same centre (C9: medium close to low in quality, too).
  EXPECT_NEAR(r[0].psnr_db, r[1].psnr_db, 3.0);
}

TEST(GroupingAccuracy, ChosenVariantsSortedLowestFirst) {
  const scene::SceneSpec spec = testing::grouping_scene(Subsystem::kShading, "");
  const std::vector<GroupingAccuracy> r =
      measure_grouping_accuracy(spec, Subsystem::kShading, {"very_high", "low"}, quick());
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].variant, "low");
  EXPECT_EQ(r[1].variant, "very_high");
  EXPECT_TRUE(r[1].reference);
}

TEST(GroupingAccuracy, BadRequestsThrow) {
  const scene::SceneSpec spec = testing::grouping_scene(Subsystem::kShading, "");
  EXPECT_THROW(measure_grouping_accuracy(spec, Subsystem::kShadows, {}, quick()), std::invalid_argument);
  EXPECT_THROW(measure_grouping_accuracy(spec, Subsystem::kPost, {"ultra"}, quick()),
               std::invalid_argument);
  GroupingAccuracyOptions bad = quick();
  bad.timed_frames = 0;
  EXPECT_THROW(measure_grouping_accuracy(spec, Subsystem::kPost, {}, bad), std::invalid_argument);
}

}  // namespace
}  // namespace frameplan::render
