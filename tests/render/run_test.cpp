// run_scene: warm-up dropped, medians and MADs, the last frame kept.
#include <gtest/gtest.h>

#include "frameplan/render/renderer.h"
#include "frameplan/render/run.h"
#include "test_scenes.h"

namespace frameplan::render {
namespace {

TEST(MedianAndMad, OddEvenAndEmpty) {
  Statistic s = median_and_mad({5, 1, 3});
  EXPECT_DOUBLE_EQ(s.median, 3);
  EXPECT_DOUBLE_EQ(s.mad, 2);  // |5-3|, |1-3|, |3-3| -> 2, 2, 0 -> 2
  s = median_and_mad({1, 2, 3, 10});
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.mad, 1.0);  // 1.5, 0.5, 0.5, 7.5 -> median 1.0
  s = median_and_mad({});
  EXPECT_DOUBLE_EQ(s.median, 0);
}

TEST(RunScene, TimesTheFramesAfterWarmUpAndKeepsTheLast) {
  const scene::SceneSpec spec = testing::small_scene("car", 1, 1, 2);
  RunOptions options;
  options.frames = 4;
  options.warmup = 2;
  const RunSummary s = run_scene(spec, options);
  EXPECT_EQ(s.frame_times_ms.size(), 4u);
  EXPECT_GT(s.frame_ms.median, 0.0);
  EXPECT_NEAR(s.fps, 1000.0 / s.frame_ms.median, 1e-9);
  EXPECT_NE(s.gl_renderer.find("llvmpipe"), std::string::npos);
  EXPECT_EQ(s.platform, "osmesa");
  EXPECT_EQ(s.mesh_triangles, 1628);
  EXPECT_EQ(s.counters.draw_calls, 2 * 3);
  // The image is frame warmup + frames - 1 = 5.
  std::unique_ptr<Platform> p = create_platform(PlatformKind::kOsmesa);
  Renderer r(*p, spec, load_mesh(spec.mesh));
  r.render_frame(5);
  EXPECT_EQ(r.read_image().rgba, s.image.rgba);
}

TEST(RunScene, BadOptionsAndBadMeshAreInvalidArguments) {
  scene::SceneSpec spec = testing::small_scene();
  RunOptions options;
  options.frames = 0;
  EXPECT_THROW(run_scene(spec, options), std::invalid_argument);
  options.frames = 1;
  spec.mesh = "/nonexistent/mesh.obj";
  EXPECT_THROW(run_scene(spec, options), ObjError);
}

TEST(RunScene, EglToo) {
  RunOptions options;
  options.platform = PlatformKind::kEgl;
  options.frames = 2;
  options.warmup = 0;
  options.time_passes = false;
  const RunSummary s = run_scene(testing::small_scene("tiger", 0, 2, 3), options);
  EXPECT_EQ(s.platform, "egl");
  EXPECT_DOUBLE_EQ(s.ambient_ms.median, 0.0);  // no pass times without pass timing
  EXPECT_GT(s.counters.fragments_lighting, 0);
}

}  // namespace
}  // namespace frameplan::render
