// The frame harness (measure/frame_harness.h) in the real renderer (OSMesa llvmpipe at
// 96x54): frames split among several fresh instances show the same animation frames, with
// the same work, as one instance does, and each instance's median is kept.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>

#include "frameplan/measure/frame_harness.h"

namespace frameplan::measure {
namespace {

scene::SceneSpec small_scene() {
  scene::SceneSpec spec;
  spec.width = 96;
  spec.height = 54;
  spec.mesh = "car";
  spec.objects = 2;
  spec.static_lights = 1;
  spec.dynamic_lights = 2;  // moving lights: the work differs from frame to frame
  spec.caster_distance = 20;
  spec.effects[scene::Subsystem::kShadows] = scene::EffectChoice{false, "depth_fail"};
  return spec;
}

HarnessOptions options(int instances, int frames) {
  HarnessOptions o;
  o.repetition.warmup_frames = 2;
  o.repetition.min_frames = frames;
  o.repetition.max_frames = frames;  // exactly `frames` timed frames
  o.repetition.instances = instances;
  return o;
}

TEST(FrameHarness, OneInstanceShowsFramesAfterTheWarmUpInOrder) {
  const ConfigMeasurement m = measure_configuration(small_scene(), options(1, 6));
  ASSERT_EQ(m.frames.size(), 6u);
  for (std::size_t i = 0; i < m.frames.size(); ++i) {
    EXPECT_EQ(m.frames[i].instance, 0);
    EXPECT_EQ(m.frames[i].frame_index, static_cast<std::int64_t>(2 + i));
  }
  ASSERT_EQ(m.instance_medians.size(), 1u);
  EXPECT_DOUBLE_EQ(m.instance_medians[0], m.frame_ms.median);
  EXPECT_EQ(m.instance_spread, 0.0);
}

TEST(FrameHarness, InstancesInterleaveAndCoverTheSameAnimationAsOne) {
  const ConfigMeasurement one = measure_configuration(small_scene(), options(1, 9));
  const ConfigMeasurement three = measure_configuration(small_scene(), options(3, 9));
  ASSERT_EQ(three.frames.size(), 9u);
  ASSERT_EQ(three.instance_medians.size(), 3u);
  std::map<std::int64_t, const FrameSample*> by_index;
  for (std::size_t i = 0; i < three.frames.size(); ++i) {
    const FrameSample& s = three.frames[i];
    EXPECT_EQ(s.instance, static_cast<int>(i % 3)) << "round-robin, frame " << i;
    EXPECT_TRUE(by_index.emplace(s.frame_index, &s).second) << "frame index twice: " << s.frame_index;
  }
  // The pooled frames are frames 2..10, as one instance renders them, and each shows the
  // same work (the renderer is deterministic per frame index).
  ASSERT_EQ(by_index.size(), one.frames.size());
  for (const FrameSample& s : one.frames) {
    ASSERT_EQ(by_index.count(s.frame_index), 1u) << s.frame_index;
    const render::FrameCounters& a = s.counters;
    const render::FrameCounters& b = by_index.at(s.frame_index)->counters;
    EXPECT_EQ(a.draw_calls, b.draw_calls) << s.frame_index;
    EXPECT_EQ(a.triangles, b.triangles) << s.frame_index;
    EXPECT_EQ(a.fragments, b.fragments) << s.frame_index;
    EXPECT_EQ(a.silhouette_edges, b.silhouette_edges) << s.frame_index;
    EXPECT_EQ(a.shadow_volume_triangles, b.shadow_volume_triangles) << s.frame_index;
  }
  // The spread is that of the instance medians.
  const auto [lo, hi] = std::minmax_element(three.instance_medians.begin(), three.instance_medians.end());
  EXPECT_GT(*lo, 0.0);
  EXPECT_NEAR(three.instance_spread, (*hi - *lo) / three.frame_ms.median, 1e-12);
}

TEST(FrameHarness, BadInstanceCountsAreRefused) {
  for (int bad : {0, 17}) {
    EXPECT_THROW(measure_configuration(small_scene(), options(bad, 4)), std::invalid_argument) << bad;
  }
}

}  // namespace
}  // namespace frameplan::measure
