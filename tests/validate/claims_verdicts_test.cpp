// Verdict logic of the claims C1-C13 on synthetic measurements: each tested claim is shown
// holding, not holding, and not measurable, with the thresholds claims.h states.
#include <gtest/gtest.h>

#include "frameplan/validate/claims.h"
#include "report_synthetic.h"

namespace frameplan::validate {
namespace {

using testing::measurements_of;
using testing::ms_for_fps;
using testing::Row;
using testing::summary_of;

const ClaimVerdict& claim(const std::vector<ClaimVerdict>& all, const std::string& id) {
  for (const ClaimVerdict& c : all) {
    if (c.id == id) return c;
  }
  throw std::runtime_error("no claim " + id);
}

// The thesis's Fig 4.3: +40% at 1 light, +200% at 8.
std::vector<Row> c1_rows(double octree_fps_1, double octree_fps_8) {
  return {{"shadows.octree_sse", 0, 1, ms_for_fps(octree_fps_1)},
          {"shadows.octree_sse", 0, 8, ms_for_fps(octree_fps_8)},
          {"shadows.depth_fail", 1, 0, ms_for_fps(100)},
          {"shadows.depth_fail", 8, 0, ms_for_fps(30)}};
}

TEST(ClaimVerdicts, EveryClaimIsJudgedInOrder) {
  const auto all = evaluate_claims(measurements_of({}));
  ASSERT_EQ(all.size(), 13u);
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].id, "C" + std::to_string(i + 1));
    EXPECT_FALSE(all[i].statement.empty());
    EXPECT_FALSE(all[i].how.empty());
    // Nothing measured: nothing can hold or fail.
    EXPECT_EQ(all[i].verdict, Verdict::kNotMeasurable) << all[i].id;
  }
  EXPECT_NE(claim(all, "C1").measured.find("not measured on this machine"), std::string::npos);
}

TEST(ClaimVerdicts, C1HoldsWhenTheOctreeGainGrowsWithLights) {
  // +40% at 1 light (140 vs 100 FPS), +200% at 8 (90 vs 30).
  const auto all = evaluate_claims(measurements_of(c1_rows(140, 90)));
  const ClaimVerdict& c1 = claim(all, "C1");
  EXPECT_EQ(c1.verdict, Verdict::kHolds) << c1.measured;
  EXPECT_NE(c1.measured.find("+40% at 1 light"), std::string::npos) << c1.measured;
  EXPECT_NE(c1.measured.find("+200% at 8"), std::string::npos) << c1.measured;
}

TEST(ClaimVerdicts, C1DoesNotHoldWhenTheGainShrinksOrIsNegative) {
  EXPECT_EQ(claim(evaluate_claims(measurements_of(c1_rows(150, 33))), "C1").verdict,
            Verdict::kDoesNotHold);  // +50% then +10%: shrinks
  EXPECT_EQ(claim(evaluate_claims(measurements_of(c1_rows(90, 90))), "C1").verdict,
            Verdict::kDoesNotHold);  // slower at 1 light
}

TEST(ClaimVerdicts, C1IsNotMeasurableWithoutStaticOctreeRows) {
  std::vector<Row> rows = c1_rows(140, 90);
  rows.erase(rows.begin(), rows.begin() + 2);
  EXPECT_EQ(claim(evaluate_claims(measurements_of(rows)), "C1").verdict, Verdict::kNotMeasurable);
}

TEST(ClaimVerdicts, C4ShadowMappingSlightlyWorseThanChanDurand) {
  const auto at = [](double sm_fps) {
    return claim(evaluate_claims(measurements_of({{"shadows.shadow_map", 1, 0, ms_for_fps(sm_fps)},
                                                  {"shadows.chan_durand", 1, 0, ms_for_fps(100)}})),
                 "C4")
        .verdict;
  };
  EXPECT_EQ(at(90), Verdict::kHolds);        // 10% worse: within kSlightly (20%)
  EXPECT_EQ(at(79), Verdict::kDoesNotHold);  // 21% worse
  EXPECT_EQ(at(120), Verdict::kDoesNotHold); // faster: not "slightly worse"
  EXPECT_EQ(claim(evaluate_claims(measurements_of({{"shadows.shadow_map", 1, 0, 5}})), "C4").verdict,
            Verdict::kNotMeasurable);
}

// C4's second half from the accuracy series: frame time against shadow_map's map size.
TEST(ClaimVerdicts, C4HigherMapResolutionCostsFrameRate) {
  const Measurements m = measurements_of({{"shadows.shadow_map", 1, 0, ms_for_fps(90)},
                                          {"shadows.chan_durand", 1, 0, ms_for_fps(100)}});
  const auto with = [&](std::vector<std::pair<int, double>> size_ms) {
    AccuracySubsystem shadows;
    shadows.subsystem = "shadows";
    for (auto [size, ms] : size_ms) shadows.points.push_back({"shadows.shadow_map", 0.05, ms, size});
    shadows.points.push_back({"shadows.depth_fail", 0.01, 3.0, 0});  // not a series point
    return claim(evaluate_claims(m, {shadows}), "C4");
  };
  EXPECT_EQ(with({{128, 2.0}, {512, 2.4}, {2048, 6.0}}).verdict, Verdict::kHolds);
  // Flat within 5%: a higher resolution does not cost frame rate here.
  EXPECT_EQ(with({{128, 2.0}, {512, 2.02}, {2048, 2.05}}).verdict, Verdict::kDoesNotHold);
  // Cheaper at a larger size by more than the noise: does not hold.
  EXPECT_EQ(with({{128, 3.0}, {512, 2.0}, {2048, 3.5}}).verdict, Verdict::kDoesNotHold);
  const ClaimVerdict c = with({{2048, 6.0}, {128, 2.0}});  // any order
  EXPECT_EQ(c.verdict, Verdict::kHolds);
  EXPECT_NE(c.measured.find("128^2 2.00 ms (IoU 0.950)"), std::string::npos) << c.measured;
  // One size only: judged on the first half, and the text says the second was not measured.
  const ClaimVerdict one = with({{512, 2.0}});
  EXPECT_EQ(one.verdict, Verdict::kHolds);
  EXPECT_NE(one.measured.find("not measured"), std::string::npos) << one.measured;
}

// The map-size sweep in the database (bench with "accuracy": true): its rows stay out of
// the points the tables compare, join their IoU, and make C4's series in the scene most of
// them share.
TEST(ClaimVerdicts, C4ReadsTheMapSizeSweepFromTheDatabase) {
  std::vector<measure::FlatSummary> flat;
  const auto sized = [&](const std::string& variant, int size, double ms, double iou, const std::string& mesh,
                         bool with_iou = true) {
    measure::FlatSummary f = summary_of({variant, 1, 0, ms, mesh});
    f.run.run_key = "run1";
    f.configuration.config_key = variant + ";" + mesh + ";" + std::to_string(size);
    f.configuration.features_json.insert(f.configuration.features_json.find("\"budget_fps\""),
                                         "\"shadow_map_size\":" + std::to_string(size) + ",");
    flat.push_back(f);
    if (!with_iou) return;
    f.summary.metric = "shadow_iou";
    f.summary.stats.median = iou;
    flat.push_back(f);
  };
  flat.push_back(summary_of({"shadows.shadow_map", 1, 0, ms_for_fps(90)}));
  flat.push_back(summary_of({"shadows.chan_durand", 1, 0, ms_for_fps(100)}));
  sized("shadows.shadow_map", 128, 2.0, 0.90, "car");
  sized("shadows.shadow_map", 512, 2.6, 0.97, "car");
  sized("shadows.shadow_map", 2048, 6.0, 0.99, "car");
  sized("shadows.thakur", 256, 3.0, 0.95, "car");
  sized("shadows.shadow_map", 4096, 1.0, 0.99, "tiger");  // another scene: left out
  sized("shadows.mccool", 64, 9.0, 0.0, "car", false);   // no IoU: not a series point
  // A second run of one configuration, slower: the series keeps the faster.
  sized("shadows.shadow_map", 512, 3.9, 0.97, "car");
  flat.back().run.run_key = flat[flat.size() - 2].run.run_key = "run2";
  Measurements m = Measurements::from_summaries(flat);
  m.source = "sweep.db";
  // The tables' points are the two at defaults; the map-size rows are apart.
  EXPECT_EQ(m.points().size(), 2u);
  ASSERT_EQ(m.map_size_points().size(), 7u);
  EXPECT_FALSE(m.map_size_points()[5].iou.has_value());
  EXPECT_DOUBLE_EQ(*m.map_size_points().front().iou, 0.90);
  const auto sm = m.frame_ms("shadows.shadow_map", 1, LightKind::kDynamic);
  ASSERT_TRUE(sm.has_value());
  EXPECT_NEAR(*sm, ms_for_fps(90), 1e-9);  // not a map-size row's time
  std::string scene;
  const std::vector<AccuracyPoint> series = map_size_series(m, scene);
  ASSERT_EQ(series.size(), 4u);
  EXPECT_EQ(scene, "car, 320x180, 1 dynamic light");
  for (const AccuracyPoint& p : series) EXPECT_NE(p.map_size, 4096);
  // By variant and size: shadow_map 128, 512, 2048, then thakur 256.
  EXPECT_EQ(series[1].map_size, 512);
  EXPECT_NEAR(series[1].error, 0.03, 1e-12);
  EXPECT_DOUBLE_EQ(series[1].cost_ms, 2.6);
  EXPECT_EQ(series[3].variant, "shadows.thakur");
  AccuracySubsystem shadows;
  shadows.subsystem = "shadows";
  shadows.points = series;
  const ClaimVerdict c = claim(evaluate_claims(m, {shadows}), "C4");
  EXPECT_EQ(c.verdict, Verdict::kHolds) << c.measured;
  EXPECT_NE(c.measured.find("2048^2 6.00 ms (IoU 0.990)"), std::string::npos) << c.measured;
  // Nothing with an IoU: no series.
  Measurements none = Measurements::from_summaries({flat.front()});
  EXPECT_TRUE(map_size_series(none, scene).empty());
}

TEST(ClaimVerdicts, C3ChanDurandBeatsTheVolumeAlgorithmsUpToEightLights) {
  std::vector<Row> rows;
  for (int l : {1, 2, 4, 8}) {
    rows.push_back({"shadows.chan_durand", l, 0, ms_for_fps(200.0 / l)});
    rows.push_back({"shadows.depth_fail", l, 0, ms_for_fps(150.0 / l)});
    rows.push_back({"shadows.mccool", l, 0, ms_for_fps(120.0 / l)});
  }
  EXPECT_EQ(claim(evaluate_claims(measurements_of(rows)), "C3").verdict, Verdict::kHolds);
  rows.push_back({"shadows.octree_sse", 4, 0, ms_for_fps(60)});  // beats chan_durand's 50 at 4
  const ClaimVerdict c3 = claim(evaluate_claims(measurements_of(rows)), "C3");
  EXPECT_EQ(c3.verdict, Verdict::kDoesNotHold);
  EXPECT_NE(c3.measured.find("shadows.octree_sse 60 at 4L"), std::string::npos) << c3.measured;
}

TEST(ClaimVerdicts, C6CrossoverAtFourteenLights) {
  std::vector<Row> rows = {
      {"shadows.shadow_map", 8, 0, ms_for_fps(40)},  {"shadows.chan_durand", 8, 0, ms_for_fps(30)},
      {"shadows.shadow_map", 16, 0, ms_for_fps(10)}, {"shadows.chan_durand", 16, 0, ms_for_fps(12)}};
  EXPECT_EQ(claim(evaluate_claims(measurements_of(rows)), "C6").verdict, Verdict::kHolds);
  rows[3].frame_ms = ms_for_fps(9);  // chan_durand no longer better at 16
  EXPECT_EQ(claim(evaluate_claims(measurements_of(rows)), "C6").verdict, Verdict::kDoesNotHold);
  rows.pop_back();
  EXPECT_EQ(claim(evaluate_claims(measurements_of(rows)), "C6").verdict, Verdict::kNotMeasurable);
}

std::vector<Row> shading_rows(double medium_share_of_low, double high_fps_at_14) {
  std::vector<Row> rows;
  for (int l : {1, 8, 9, 14, 16}) {
    const double low = 6000.0 / l;
    rows.push_back({"shading.low", l, 0, ms_for_fps(low)});
    rows.push_back({"shading.medium", l, 0, ms_for_fps(low * medium_share_of_low)});
    rows.push_back({"shading.high", l, 0,
                    ms_for_fps(l == 14 ? high_fps_at_14 : low * 0.6)});
  }
  return rows;
}

TEST(ClaimVerdicts, C7ShaderGroups) {
  // medium at 90% of low; high at 14 lights 61 FPS (budget 60).
  EXPECT_EQ(claim(evaluate_claims(measurements_of(shading_rows(0.9, 61))), "C7").verdict,
            Verdict::kHolds);
  // medium at 70% of low: not "only slightly slower".
  EXPECT_EQ(claim(evaluate_claims(measurements_of(shading_rows(0.7, 61))), "C7").verdict,
            Verdict::kDoesNotHold);
  // high misses the budget at 14 lights.
  EXPECT_EQ(claim(evaluate_claims(measurements_of(shading_rows(0.9, 50))), "C7").verdict,
            Verdict::kDoesNotHold);
}

TEST(ClaimVerdicts, C10CpuBeatsGpuAndVeryHighCostsMore) {
  const auto rows = [](double cpu_high_ms, double very_high_ms) {
    std::vector<Row> r;
    for (int n : {25, 125}) {
      r.push_back({"physics.cpu.high", 1, 0, cpu_high_ms, "battleship", n});
      r.push_back({"physics.gpu.high", 1, 0, 8.0, "battleship", n});
      r.push_back({"physics.cpu.very_high", 1, 0, very_high_ms, "battleship", n});
    }
    return r;
  };
  EXPECT_EQ(claim(evaluate_claims(measurements_of(rows(5, 9))), "C10").verdict, Verdict::kHolds);
  EXPECT_EQ(claim(evaluate_claims(measurements_of(rows(10, 12))), "C10").verdict,
            Verdict::kDoesNotHold);  // the GPU faster at every level
  EXPECT_EQ(claim(evaluate_claims(measurements_of(rows(5, 4))), "C10").verdict,
            Verdict::kDoesNotHold);  // very_high cheaper than high
}

TEST(ClaimVerdicts, C11HighFitsFifteenHundredToSevenThousandFiveHundred) {
  const auto rows = [](double high_ms_at_7500) {
    return std::vector<Row>{
        {"particles.cpu.high", 1, 0, 5, "battleship", 1, 1500},
        {"particles.cpu.high", 1, 0, high_ms_at_7500, "battleship", 1, 7500},
        {"particles.cpu.very_high", 1, 0, 7, "battleship", 1, 1500},
        {"particles.cpu.very_high", 1, 0, 30, "battleship", 1, 7500}};
  };
  EXPECT_EQ(claim(evaluate_claims(measurements_of(rows(16))), "C11").verdict, Verdict::kHolds);
  EXPECT_EQ(claim(evaluate_claims(measurements_of(rows(17))), "C11").verdict,
            Verdict::kDoesNotHold);  // 17 ms > the 16.7 ms budget of 60 FPS
}

TEST(ClaimVerdicts, C13IsNeverMeasurable) {
  EXPECT_EQ(claim(evaluate_claims(measurements_of(shading_rows(0.9, 61))), "C13").verdict,
            Verdict::kNotMeasurable);
  EXPECT_STREQ(verdict_name(Verdict::kHolds), "holds");
  EXPECT_STREQ(verdict_name(Verdict::kDoesNotHold), "does not hold");
  EXPECT_STREQ(verdict_name(Verdict::kNotMeasurable), "not measurable here");
}

}  // namespace
}  // namespace frameplan::validate
