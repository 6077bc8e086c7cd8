// The features a variant's own settings determine (work_features.h), the laws they let
// a model recover, and the threshold the renderer really uses.
#include "frameplan/model/work_features.h"

#include <gtest/gtest.h>

#include <cmath>

#include "frameplan/model/composition.h"
#include "frameplan/model/models_file.h"
#include "frameplan/render/lighting/illumination.h"
#include "frameplan/render/physics/gpu_world.h"
#include "frameplan/render/shadows/settings.h"
#include "frameplan/scene/layout.h"
#include "synthetic_rows.h"

namespace frameplan::model {
namespace {

using test_rows::synthetic_row;

// The model's N is the renderer's: the frame harness renders with the default settings.
TEST(WorkFeatures, IlluminationLowLightCapIsTheRenderersDefault) {
  EXPECT_EQ(kIlluminationLowMaxLights, render::IlluminationSettings{}.low_max_lights);
}

// The cube maps the layout counts texels in are the ones shadow_map and chan_durand draw.
TEST(WorkFeatures, CubeMapSizeIsTheRenderersDefault) {
  EXPECT_EQ(scene::kCubeMapSize, render::ShadowSettings{}.shadow_map_size);
}

// The model's hashed-grid table is the GPU world's, at the floor, around it and far past it.
TEST(WorkFeatures, GpuGridBucketsAreTheGpuWorlds) {
  for (std::int64_t n : {0, 1, 25, 511, 512, 513, 1000, 1024, 2000, 65537, 1000000}) {
    EXPECT_EQ(gpu_grid_buckets(n),
              static_cast<std::int64_t>(render::physics::gpu_grid_buckets(static_cast<std::size_t>(n))))
        << n << " bodies";
  }
  EXPECT_EQ(gpu_grid_buckets(512), 1024);
  EXPECT_EQ(gpu_grid_buckets(513), 2048);
}

// Only the GPU physics variants carry the grid, its load growing as the square of the
// bodies while the table stays at its floor and linearly once it grows with them.
TEST(WorkFeatures, GpuPhysicsCarriesTheHashedGridsLoad) {
  const Observation scene = scene_observation(0, 1, 4136 * 250, 250, 0, 2073600);
  const Observation gpu = part_observation(scene, "physics.gpu.low", false);
  EXPECT_EQ(gpu[Feature::kGridBuckets], 1024);
  EXPECT_DOUBLE_EQ(gpu[Feature::kBucketLoad], 250.0 * 250.0 / 1024.0);
  const Observation cpu = part_observation(scene, "physics.cpu.low", false);
  EXPECT_EQ(cpu[Feature::kGridBuckets], 0);
  EXPECT_EQ(cpu[Feature::kBucketLoad], 0);
  EXPECT_EQ(part_observation(scene, "frame.base", false)[Feature::kBucketLoad], 0);
  const auto load = [](int n) {
    return part_observation(scene_observation(0, 1, 4136 * n, n, 0, 2073600), "physics.gpu.off",
                            false)[Feature::kBucketLoad];
  };
  EXPECT_DOUBLE_EQ(load(500) / load(250), 4.0);   // the table at its floor: quadratic
  EXPECT_DOUBLE_EQ(load(2000) / load(1000), 2.0);  // 2048 -> 4096 buckets: linear
}

TEST(WorkFeatures, IlluminationLowShadesOnlyTheMostImportantLights) {
  const Observation scene = scene_observation(5, 20, 1628, 1, 0, 57600);
  EXPECT_EQ(scene[Feature::kLights], 25);
  EXPECT_EQ(scene[Feature::kSceneLights], 25);
  const Observation low = part_observation(scene, "frame.base", true);
  EXPECT_EQ(low[Feature::kLights], 8);
  EXPECT_EQ(low[Feature::kSceneLights], 25);
  EXPECT_DOUBLE_EQ(low[Feature::kDynamicLights], 8.0 * 20 / 25);
  EXPECT_DOUBLE_EQ(low[Feature::kStaticLights], 8.0 * 5 / 25);
  const Observation all = part_observation(scene, "frame.base", false);
  EXPECT_EQ(all[Feature::kLights], 25);
  // Fewer lights than the cap: every one is shaded.
  const Observation few =
      part_observation(scene_observation(0, 6, 1628, 1, 0, 57600), "illumination.low", true);
  EXPECT_EQ(few[Feature::kLights], 6);
  EXPECT_EQ(few[Feature::kDynamicLights], 6);
}

TEST(WorkFeatures, CpuSimulationsThreadPastTheirThresholds) {
  auto physics = [](int objects, const char* v) {
    return part_observation(scene_observation(0, 1, 4136, objects, 0, 1), v, false);
  };
  EXPECT_EQ(physics(511, "physics.cpu.high")[Feature::kSerial], 1);
  EXPECT_EQ(physics(511, "physics.cpu.high")[Feature::kParallel], 0);
  EXPECT_EQ(physics(512, "physics.cpu.high")[Feature::kSerial], 0);
  EXPECT_EQ(physics(512, "physics.cpu.high")[Feature::kParallel], 1);
  EXPECT_EQ(physics(2000, "physics.gpu.high")[Feature::kParallel], 0);  // no CPU threads
  auto particles = [](int count, const char* v) {
    return part_observation(scene_observation(0, 1, 4136, 1, count, 1), v,
                            false)[Feature::kParallel];
  };
  // Live particles: the spec's count times the level's share (low keeps 25%).
  EXPECT_EQ(particle_share("particles.cpu.low"), 0.25);
  EXPECT_EQ(particle_share("particles.gpu.medium"), 0.5);
  EXPECT_EQ(particle_share("particles.cpu.high"), 0.75);
  EXPECT_EQ(particle_share("particles.cpu.very_high"), 1.0);
  EXPECT_EQ(particle_share("physics.cpu.low"), 1.0);
  EXPECT_EQ(particles(16383, "particles.cpu.very_high"), 0);
  EXPECT_EQ(particles(16384, "particles.cpu.very_high"), 1);
  EXPECT_EQ(particles(65532, "particles.cpu.low"), 0);  // 16383 live
  EXPECT_EQ(particles(65536, "particles.cpu.low"), 1);  // 16384 live
  EXPECT_EQ(particles(1000000, "particles.gpu.low"), 0);
}

TEST(WorkFeatures, SilhouetteGrowsWithTheSquareRootOfTheFaces) {
  const Observation one = scene_observation(0, 1, 9664, 1, 0, 1);
  EXPECT_DOUBLE_EQ(one[Feature::kSilhouette], std::sqrt(9664.0));
  // Four copies of the mesh: four silhouettes (polygons counts every copy).
  const Observation four = scene_observation(0, 1, 4 * 9664, 4, 0, 1);
  EXPECT_DOUBLE_EQ(four[Feature::kSilhouette], 4 * std::sqrt(9664.0));
}

double base_ms(double lights, double pixels, double polygons) {
  return 0.4 + 2e-6 * pixels + 1e-6 * lights * pixels + 2e-6 * lights * polygons;
}

// Illumination low over 4..65 lights: the frame is the base frame at min(L, 8) lights
// plus the grouping's own passes, a law "base(L) + non-negative increment" cannot
// express (the frame falls below the base past 8 lights). With shaded lights as the
// feature the fit recovers it: held-out light counts within 1% median and 3% p95 (the
// rows are exact; with 4 lights held out every remaining row shades 8, so the per-light
// slope is unidentified there), and a frame at 40 lights, never measured, within 1%.
TEST(WorkFeatures, IlluminationLowLawIsRecovered) {
  auto increment = [](double shaded, double pixels) { return 0.3 + 1e-6 * pixels + 0.02 * shaded; };
  std::vector<measure::FlatSummary> rows;
  for (std::int64_t polygons : {599, 1628, 4136, 9664}) {
    for (int lights : {1, 2, 4, 8, 16}) {
      for (std::int64_t px : {57600, 230400}) {
        rows.push_back(
            synthetic_row("frame.base", lights, px, polygons,
                base_ms(lights, static_cast<double>(px), static_cast<double>(polygons))));
      }
    }
  }
  for (int lights : {4, 8, 12, 16, 25, 35, 50, 65}) {
    for (std::int64_t px : {57600, 230400}) {
      const double shaded = std::min(lights, kIlluminationLowMaxLights);
      const double p = static_cast<double>(px);
      rows.push_back(synthetic_row("illumination.low", lights, px, 1628,
                         base_ms(shaded, p, 1628) + increment(shaded, p)));
    }
  }
  const ModelsFile m = fit_models(rows, "synthetic");
  const VariantModel& low = m.variants.at("illumination.low");
  EXPECT_TRUE(low.on_base);
  EXPECT_EQ(low.cv_lights.folds, 8);
  EXPECT_LT(low.cv_lights.median_abs_rel_error, 0.01) << low.fit.brief();
  EXPECT_LT(low.cv_lights.p95_abs_rel_error, 0.03) << low.fit.brief();
  scene::SceneSpec spec;
  spec.width = 640;
  spec.height = 360;
  spec.mesh = "car";
  spec.dynamic_lights = 40;
  spec.effects[scene::Subsystem::kIllumination] = {false, "low"};
  const FramePrediction p = predict_frame(m, spec);
  const double truth = base_ms(8, 230400, 1628) + increment(8, 230400);
  EXPECT_NEAR(p.frame_ms, truth, 0.01 * truth);
  EXPECT_LE(p.low_ms, p.frame_ms);
  EXPECT_GE(p.high_ms, p.frame_ms);
}

// Every per-light part of a frame with illumination low sees the shaded count: the base
// and a shadow algorithm cost the same at 20 lights as at 8.
TEST(WorkFeatures, IlluminationLowCapsEveryPartsLights) {
  std::vector<measure::FlatSummary> rows;
  for (std::int64_t polygons : {599, 1628, 4136, 9664}) {
    for (int lights : {1, 2, 4, 8, 16}) {
      for (std::int64_t px : {57600, 230400}) {
        const double b = base_ms(lights, static_cast<double>(px), static_cast<double>(polygons));
        rows.push_back(synthetic_row("frame.base", lights, px, polygons, b));
        rows.push_back(synthetic_row("shadows.shadow_map", lights, px, polygons,
                           b + 0.1 * lights + 1e-5 * lights * static_cast<double>(polygons)));
      }
    }
  }
  const ModelsFile m = fit_models(rows, "synthetic");
  scene::SceneSpec spec;
  spec.width = 640;
  spec.height = 360;
  spec.mesh = "car";
  spec.effects[scene::Subsystem::kShadows] = {false, "shadow_map"};
  spec.dynamic_lights = 8;
  const FramePrediction at8 = predict_frame(m, spec);
  spec.dynamic_lights = 20;
  const FramePrediction all20 = predict_frame(m, spec);
  spec.effects[scene::Subsystem::kIllumination] = {false, "low"};
  const FramePrediction low20 = predict_frame(m, spec);
  ASSERT_EQ(low20.parts.size(), 3u);  // base, shadows, illumination (unmodelled here)
  EXPECT_NEAR(low20.parts[0].cost.frame_ms, at8.parts[0].cost.frame_ms, 1e-12);
  EXPECT_NEAR(low20.parts[1].cost.frame_ms, at8.parts[1].cost.frame_ms, 1e-12);
  EXPECT_GT(all20.parts[1].cost.frame_ms, 2 * at8.parts[1].cost.frame_ms);
  ASSERT_EQ(low20.unmodelled.size(), 1u);
  EXPECT_EQ(low20.unmodelled[0], "illumination.low");
}

// CPU physics: serial below 512 bodies, threads from there on (a fixed wake-up cost,
// the per-body work split). The threaded form is chosen over a straight line, predicts
// the held-out serial counts within 1% (exact rows), and the full fit predicts an
// unmeasured count in each regime within 1%.
TEST(WorkFeatures, PhysicsThreadingStepIsRecovered) {
  auto truth = [](int n) { return n < 512 ? 0.005 + 1e-4 * n : 0.7 + 6e-5 * n; };
  std::vector<measure::FlatSummary> rows;
  // One frame.base row: fit_models needs the base, though simulations do not use it.
  rows.push_back(synthetic_row("frame.base", 1, 57600, 1628, 1.0));
  for (int n : {25, 50, 75, 100, 125, 250, 500, 1000, 2000}) {
    rows.push_back(
        synthetic_row("physics.cpu.high", 1, 1920 * 1080, 4136LL * n, truth(n), {.objects = n}));
  }
  const ModelsFile m = fit_models(rows, "synthetic");
  const VariantModel& v = m.variants.at("physics.cpu.high");
  EXPECT_EQ(v.form, "bodies, threaded") << v.fit.brief();
  EXPECT_EQ(v.cv_lights.folds, 9);
  EXPECT_LT(v.cv_lights.median_abs_rel_error, 0.01);
  for (int n : {300, 1500}) {
    const Observation x = part_observation(scene_observation(0, 1, 4136LL * n, n, 0, 1920 * 1080),
                                           "physics.cpu.high", false);
    EXPECT_NEAR(predict(v.fit, x).frame_ms, truth(n), 0.01 * truth(n)) << n;
  }
}

}  // namespace
}  // namespace frameplan::model
