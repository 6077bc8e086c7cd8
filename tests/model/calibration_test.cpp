// Calibrated prediction intervals (cross_validation.h): the conformal scale, the nested
// coverage check, and coverage on synthetic data whose noise is known.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "frameplan/model/cross_validation.h"
#include "frameplan/model/fit.h"
#include "synthetic_rows.h"

namespace frameplan::model {
namespace {

using test_rows::form_of;

Observation obs(int lights, double pixels, double ms) {
  Observation o;
  o[Feature::kLights] = lights;
  o[Feature::kDynamicLights] = lights;
  o[Feature::kPixels] = pixels;
  o.frame_ms = ms;
  o.group = "lights=" + std::to_string(lights);
  return o;
}

TEST(ConformalScale, IsTheCeilQuantileOfTheScores) {
  std::vector<double> scores;
  for (int i = 19; i >= 1; --i) scores.push_back(i);  // unsorted on purpose
  // n = 19: the ceil(0.9 x 20) = 18th smallest.
  EXPECT_DOUBLE_EQ(conformal_scale(scores), 18);
  // n = 9: ceil(0.9 x 10) = 9, the largest.
  EXPECT_DOUBLE_EQ(conformal_scale({5, 1, 2, 3, 4, 6, 7, 8, 9}), 9);
  // Too few scores for the level: the largest, never past it.
  EXPECT_DOUBLE_EQ(conformal_scale({0.5, 2.5}), 2.5);
  EXPECT_DOUBLE_EQ(conformal_scale({}), 1);
  EXPECT_DOUBLE_EQ(conformal_scale({3, 1, 2}, 0.5), 2);  // ceil(0.5 x 4) = 2nd
}

TEST(CalibrateNested, JudgesEachGroupByTheScaleCalibratedWithoutIt) {
  CvResult cv;
  cv.scores = {0.5, 1.5, 2.5, 0.2};
  cv.row_index = {0, 1, 2, 3};
  cv.abs_rel_errors = {0, 0, 0, 0};
  cv.predictions = 4;
  const std::vector<std::string> labels = {"a", "a", "b", "b"};
  std::vector<std::string> asked;
  calibrate_nested(cv, labels, [&](const std::string& g) {
    asked.push_back(g);
    // Without "a": scale 1; without "b": scale 3 (a single score each).
    return g == "a" ? std::vector<double>{1.0} : std::vector<double>{3.0};
  });
  ASSERT_EQ(asked.size(), 2u);  // once per group
  ASSERT_EQ(cv.inside90.size(), 4u);
  EXPECT_TRUE(cv.inside90[0]);   // 0.5 <= 1
  EXPECT_FALSE(cv.inside90[1]);  // 1.5 > 1
  EXPECT_TRUE(cv.inside90[2]);   // 2.5 <= 3
  EXPECT_TRUE(cv.inside90[3]);   // 0.2 <= 3
  EXPECT_DOUBLE_EQ(cv.coverage90, 0.75);
}

// The score of a held-out row is the interval_scale that just contains it: scaling the
// fold's interval by each row's score puts that row on the interval's edge.
TEST(CrossValidation, ScoresAreTheScaleThatJustCoversTheRow) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0, 0.04);
  std::vector<Observation> rows;
  for (int l = 1; l <= 8; ++l) {
    for (double px : {0.5e6, 1e6})
      rows.push_back(obs(l, px, (1 + 3e-7 * l * px) * (1 + noise(rng))));
  }
  const ModelForm f = form_of({"1", "lights*pixels"});
  const CvResult cv = cross_validate(f, rows);
  ASSERT_EQ(cv.scores.size(), rows.size());
  ASSERT_EQ(cv.inside90_raw.size(), rows.size());
  int checked = 0;
  for (std::size_t j = 0; j < cv.scores.size(); ++j) {
    std::vector<Observation> train;
    for (const Observation& r : rows) {
      if (r.group != rows[cv.row_index[j]].group) train.push_back(r);
    }
    FitResult model = fit(f, train);
    model.interval_scale = cv.scores[j];
    const Prediction p = predict(model, rows[cv.row_index[j]]);
    const double y = rows[cv.row_index[j]].frame_ms;
    const double edge =
        std::min(std::fabs(p.high_ms - y), std::fabs(y - (2 * p.frame_ms - p.high_ms)));
    EXPECT_NEAR(edge, 0, 1e-9 * y) << j;
    EXPECT_EQ(cv.inside90_raw[j], cv.scores[j] <= 1) << j;
    ++checked;
  }
  EXPECT_EQ(checked, 16);
}

// Configurations held out a whole group at a time, each group with its own deviation from
// the form (a random 8% multiplicative effect per light count, beside 2% row noise): the
// discrepancy a cost model meets on configurations it has not seen. Intervals scaled by
// the conformal scale of the leave-one-group-out scores cover fresh groups at 90%:
// averaged over 40 training sets of 12 groups, each judged on 60 fresh groups of 3 rows
// (7200 draws; the share's spread is dominated by the training sets', about +-0.02), the
// coverage must lie in [0.85, 0.95]; the nested estimate calibrate_nested() reports from
// the training rows alone must land in [0.82, 0.97] on average over the first 10 sets.
TEST(Calibration, CoversFreshGroupsAtNinetyPercent) {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> row_noise(0, 0.02), group_effect(0, 0.08);
  std::uniform_int_distribution<int> lights(1, 24);
  const double pixels[] = {0.5e6, 1e6, 2e6};
  auto truth = [](int l, double px) { return 0.8 + 0.05 * l + 4e-8 * l * px; };
  auto group_rows = [&](int l) {
    const double u = group_effect(rng);
    std::vector<Observation> g;
    for (double px : pixels) g.push_back(obs(l, px, truth(l, px) * (1 + u) * (1 + row_noise(rng))));
    return g;
  };
  const ModelForm f = form_of({"1", "lights", "lights*pixels"});
  int inside = 0, inside_raw = 0, total = 0;
  double nested_sum = 0;
  const int sets = 40, nested_sets = 10;  // the nested estimate refits 12 x 11 times a set
  for (int set = 0; set < sets; ++set) {
    std::vector<Observation> train;
    for (int l = 2; l <= 24; l += 2) {
      for (const Observation& o : group_rows(l)) train.push_back(o);
    }
    CvResult cv = cross_validate(f, train);
    ASSERT_EQ(cv.folds, 12);
    if (set < nested_sets) {
      std::vector<std::string> labels;
      for (const Observation& o : train) labels.push_back(o.group);
      calibrate_nested(cv, labels, [&](const std::string& g) {
        std::vector<Observation> rest;
        for (const Observation& o : train) {
          if (o.group != g) rest.push_back(o);
        }
        return cross_validate(f, rest).scores;
      });
      nested_sum += cv.coverage90;
    }
    FitResult model = fit(f, train);
    ASSERT_TRUE(model.usable()) << model.brief();
    FitResult raw = model;
    model.interval_scale = conformal_scale(cv.scores);
    for (int t = 0; t < 60; ++t) {
      for (const Observation& o : group_rows(lights(rng))) {
        const Prediction p = predict(model, o), q = predict(raw, o);
        inside += (p.low_ms <= o.frame_ms && o.frame_ms <= p.high_ms) ? 1 : 0;
        inside_raw += (q.low_ms <= o.frame_ms && o.frame_ms <= q.high_ms) ? 1 : 0;
        ++total;
      }
    }
  }
  const double coverage = inside / static_cast<double>(total);
  const double coverage_raw = inside_raw / static_cast<double>(total);
  const double nested = nested_sum / nested_sets;
  std::printf("fresh groups: calibrated %.3f, covariance alone %.3f; nested estimate %.3f\n",
              coverage, coverage_raw, nested);
  EXPECT_GE(coverage, 0.85);
  EXPECT_LE(coverage, 0.95);
  EXPECT_GE(nested, 0.82);
  EXPECT_LE(nested, 0.97);
}

// Where the form misses a term (a quadratic cost in the light count), held-out light
// counts err far more than the in-sample scatter: the covariance interval covers well
// under 90% of them, the calibrated one (nested) about 90%. Tolerances: 16 groups of 3
// rows, so the nested coverage of one set is a share of 48 with correlated rows; it must
// lie in [0.85, 1.0], the covariance interval's below 0.85, the scale above 1.2.
TEST(Calibration, WidensIntervalsForModelDiscrepancy) {
  std::mt19937_64 rng(23);
  std::normal_distribution<double> row_noise(0, 0.01);
  std::vector<Observation> rows;
  for (int l = 1; l <= 16; ++l) {
    for (double px : {0.5e6, 1e6, 2e6}) {
      rows.push_back(obs(l, px, (0.5 + 0.05 * l * l + 1e-7 * l * px) * (1 + row_noise(rng))));
    }
  }
  const ModelForm f = form_of({"1", "lights", "lights*pixels"});
  CvResult cv = cross_validate(f, rows);
  std::vector<std::string> labels;
  for (const Observation& o : rows) labels.push_back(o.group);
  calibrate_nested(cv, labels, [&](const std::string& g) {
    std::vector<Observation> rest;
    for (const Observation& o : rows) {
      if (o.group != g) rest.push_back(o);
    }
    return cross_validate(f, rest).scores;
  });
  std::printf(
      "discrepancy: covariance interval covers %.3f, calibrated (nested) %.3f, scale %.2f\n",
      cv.coverage90_raw, cv.coverage90, conformal_scale(cv.scores));
  EXPECT_LT(cv.coverage90_raw, 0.85);
  EXPECT_GE(cv.coverage90, 0.85);
  EXPECT_LE(cv.coverage90, 1.0);
  EXPECT_GT(conformal_scale(cv.scores), 1.2);
}

}  // namespace
}  // namespace frameplan::model
