// The frame harness (measure/frame_harness.h) in the real renderer (OSMesa llvmpipe at
// 96x54): timed frames sample the whole animation cycle in any prefix; frames split among
// several fresh instances show the same animation frames, with the same work, as one
// instance does, and each instance's median is kept.
#include <gtest/gtest.h>
#include <sched.h>

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>
#include <vector>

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

TEST(FrameHarness, EveryPrefixOfTheScheduleSpreadsOverTheWholeSwing) {
  // The stopping rule may end after any batch: each prefix of n timed frames leaves no gap
  // in the 240-frame swing wider than twice an even spacing (the worst n up to 120 reaches
  // 1.98x), and the first 120 frames are all different frames.
  std::vector<std::int64_t> frames;
  for (int n = 0; n < 120; ++n) {
    const std::int64_t f = sampled_frame(n);
    ASSERT_GE(f, 0) << n;
    ASSERT_LT(f, 240) << n;
    frames.push_back(f);
    if (n < 1) continue;
    std::vector<std::int64_t> sorted = frames;
    std::sort(sorted.begin(), sorted.end());
    std::int64_t widest = sorted.front() + 240 - sorted.back();  // across the wrap
    for (std::size_t i = 1; i < sorted.size(); ++i) widest = std::max(widest, sorted[i] - sorted[i - 1]);
    const double even = 240.0 / static_cast<double>(frames.size());
    EXPECT_LE(static_cast<double>(widest), 2.0 * even) << "after " << frames.size() << " frames";
  }
  EXPECT_EQ(std::set<std::int64_t>(frames.begin(), frames.end()).size(), frames.size());
  // Fifteen frames (the reference sweeps' batch) reach both ends of the swing's range.
  const auto [lo, hi] = std::minmax_element(frames.begin(), frames.begin() + 15);
  EXPECT_LT(*lo, 20);
  EXPECT_GT(*hi, 220);
}

TEST(FrameHarness, OneInstanceShowsTheScheduledFramesInOrder) {
  const ConfigMeasurement m = measure_configuration(small_scene(), options(1, 6));
  ASSERT_EQ(m.frames.size(), 6u);
  for (std::size_t i = 0; i < m.frames.size(); ++i) {
    EXPECT_EQ(m.frames[i].instance, 0);
    EXPECT_EQ(m.frames[i].frame_index, sampled_frame(static_cast<int>(i)));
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
    EXPECT_EQ(s.frame_index, sampled_frame(static_cast<int>(i))) << "one schedule, frame " << i;
    EXPECT_TRUE(by_index.emplace(s.frame_index, &s).second) << "frame index twice: " << s.frame_index;
  }
  // The pooled frames are the ones one instance renders, and each shows the same work
  // (the renderer is deterministic per frame index).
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

// Every frame is followed by a host probe, and says where it ran. Pinned, every frame (the
// warm-up too) runs on the CPU chosen, which is the one with the fastest probe, and the
// thread's affinity is given back; unpinned, nothing is chosen.
TEST(FrameHarness, ProbesTheHostAndPinsToTheFastestCpuWhenAsked) {
  cpu_set_t before;
  CPU_ZERO(&before);
  ASSERT_EQ(sched_getaffinity(0, sizeof before, &before), 0);
  const int cpus = CPU_COUNT(&before);

  const ConfigMeasurement free = measure_configuration(small_scene(), options(1, 6));
  EXPECT_EQ(free.pinned_cpu, -1);
  EXPECT_TRUE(free.cpu_probes.empty());
  EXPECT_EQ(free.host_probe_ms.count, 6);
  EXPECT_GT(free.host_probe_ms.median, 0.0);
  for (const FrameSample& s : free.frames) {
    EXPECT_GE(s.cpu, 0);
    EXPECT_GT(s.host_probe_ms, 0.0);
  }

  HarnessOptions o = options(1, 6);
  o.pin_fastest_cpu = true;
  const ConfigMeasurement pinned = measure_configuration(small_scene(), o);
  if (cpus < 2) {
    EXPECT_EQ(pinned.pinned_cpu, -1);
  } else {
    ASSERT_EQ(pinned.cpu_probes.size(), static_cast<std::size_t>(cpus));
    const auto best = std::min_element(
        pinned.cpu_probes.begin(), pinned.cpu_probes.end(),
        [](const CpuProbe& a, const CpuProbe& b) { return a.median_ms < b.median_ms; });
    EXPECT_EQ(pinned.pinned_cpu, best->cpu);
    for (const FrameSample& s : pinned.frames) EXPECT_EQ(s.cpu, pinned.pinned_cpu);
  }
  cpu_set_t after;
  CPU_ZERO(&after);
  ASSERT_EQ(sched_getaffinity(0, sizeof after, &after), 0);
  EXPECT_TRUE(CPU_EQUAL(&before, &after));
}

TEST(FrameHarness, BadInstanceCountsAreRefused) {
  for (int bad : {0, 17}) {
    EXPECT_THROW(measure_configuration(small_scene(), options(bad, 4)), std::invalid_argument) << bad;
  }
}

}  // namespace
}  // namespace frameplan::measure
