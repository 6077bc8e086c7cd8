// Moving models between the two shipped machines (model/calibrate.h): the source's models
// adapted with k of the target's frames predict the target's other frames.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "frameplan/measure/perf_db.h"
#include "frameplan/model/calibrate.h"
#include "frameplan/model/composition.h"
#include "../skip_under_sanitizers.h"

namespace frameplan::model {
namespace {

const std::string kData = std::string(FRAMEPLAN_SOURCE_DIR) + "/data";
const char* kXeon = "84017e46351272e3";
const char* kEpyc = "6aec72d885c7b916";

const std::vector<measure::FlatSummary>& rows_of(const std::string& machine) {
  static std::map<std::string, std::vector<measure::FlatSummary>> cache;
  auto& rows = cache[machine];
  if (rows.empty()) {
    measure::PerfDb db = measure::PerfDb::open(":memory:", measure::PerfDb::Mode::kCreate);
    db.import_csv(kData + "/perf/" + machine + "/reference.csv");
    rows = db.summaries();
  }
  return rows;
}

const ModelsFile& models_of(const std::string& machine) {
  static std::map<std::string, ModelsFile> cache;
  auto it = cache.find(machine);
  if (it == cache.end()) it = cache.emplace(machine, read_models_file(kData + "/models/" + machine + ".json")).first;
  return it->second;
}

struct Direction {
  const char* source;
  const char* target;
};
const Direction kDirections[] = {{kXeon, kEpyc}, {kEpyc, kXeon}};

// The calibration's target: 40 calibration rows bring the other machine's models to a median
// error of 6% and a p95 of 20% on every other drawn frame of the target, in both
// directions, and beat every baseline there.
TEST(Transfer, FortyRowsMeetTheTargetsInBothDirections) {
  SKIP_UNDER_SANITIZERS();
  for (const Direction& d : kDirections) {
    const std::vector<TransferPoint> p = evaluate_transfer(models_of(d.source), rows_of(d.target), {40}, true);
    ASSERT_EQ(p.size(), 1u);
    const TransferPoint& t = p[0];
    SCOPED_TRACE(std::string(d.source) + " -> " + d.target);
    EXPECT_GT(t.predicted_rows, 500);
    EXPECT_LE(t.method_median, 0.06);
    EXPECT_LE(t.method_p95, 0.20);
    EXPECT_LT(t.method_median, t.unchanged_median);
    EXPECT_LT(t.method_p95, t.unchanged_p95);
    EXPECT_LT(t.method_median, t.fresh_median);
    EXPECT_LT(t.method_p95, t.fresh_p95);
    EXPECT_LT(t.method_median, t.global_median);
    EXPECT_LT(t.method_p95, t.global_p95);
  }
}

// Against the three baselines at every k: better than the unchanged models everywhere;
// better than one global scale from 20 rows on, and within a point of it below (where
// the cross-validation over 5-10 rows cannot yet tell one scale from several).
TEST(Transfer, BeatsTheBaselinesFromTwentyRowsAndMatchesOneScaleBelow) {
  SKIP_UNDER_SANITIZERS();
  for (const Direction& d : kDirections) {
    SCOPED_TRACE(std::string(d.source) + " -> " + d.target);
    for (const TransferPoint& t : evaluate_transfer(models_of(d.source), rows_of(d.target), {5, 10, 20, 80, 200}, false)) {
      SCOPED_TRACE("k=" + std::to_string(t.k));
      EXPECT_LT(t.method_median, t.unchanged_median);
      EXPECT_LT(t.method_p95, t.unchanged_p95);
      if (t.k >= 20) {
        EXPECT_LT(t.method_median, t.global_median);
        EXPECT_LT(t.method_p95, t.global_p95);
      } else {
        EXPECT_LE(t.method_median, t.global_median + 0.01);
        EXPECT_LE(t.method_p95, t.global_p95 + 0.01);
      }
    }
  }
}

// The models file the calibration writes predicts exactly what the calibration computed,
// and its intervals are wider than the same scales without the scales' own uncertainty.
TEST(Calibration, AppliedModelsPredictTheCalibratedFramesWithWiderIntervals) {
  std::vector<CalibrationRow> rows = calibration_rows(rows_of(kEpyc));
  if (kUnderSanitizers) {  // every 8th row: the same code on fewer rows
    std::vector<CalibrationRow> some;
    for (std::size_t i = 0; i < rows.size(); i += 8) some.push_back(rows[i]);
    rows = some;
  }
  const ModelsFile& source = models_of(kXeon);
  const Contributions c = contributions(source, rows);
  std::vector<double> measured;
  for (const CalibrationRow& r : rows) measured.push_back(r.measured_ms);
  const std::vector<int> design = choose_design(c, 40);
  ASSERT_EQ(design.size(), 40u);
  EXPECT_EQ(std::set<int>(design.begin(), design.end()).size(), 40u);
  for (int i : design) EXPECT_TRUE(c.predictable[static_cast<std::size_t>(i)]);
  const Calibration cal = fit_calibration(c, measured, design);
  EXPECT_GT(cal.shared_scale, 0.5);
  EXPECT_LT(cal.shared_scale, 2.0);
  Calibration certain = cal;
  for (auto& row : certain.log_covariance) std::fill(row.begin(), row.end(), 0.0);
  const ModelsFile adapted = apply_calibration(source, cal, "test");
  const ModelsFile exact = apply_calibration(source, certain, "test");
  int wider = 0;
  for (std::size_t i = 0; i < rows.size(); i += 7) {
    if (!c.predictable[i]) continue;
    const FramePrediction p = predict_frame(adapted, rows[i].spec);
    const FramePrediction q = predict_frame(exact, rows[i].spec);
    EXPECT_NEAR(p.frame_ms, calibrated_ms(c, cal, static_cast<int>(i)), 1e-9 * p.frame_ms) << rows[i].config_key;
    EXPECT_GE(p.high_ms - p.frame_ms, (q.high_ms - q.frame_ms) * (1 - 1e-9)) << rows[i].config_key;
    wider += p.high_ms - p.frame_ms > 1.001 * (q.high_ms - q.frame_ms) ? 1 : 0;
  }
  EXPECT_GT(wider, 0);
}

// The design earns its keep: 40 rows it chooses predict the rest better than 40 drawn at
// random (the mean over five draws).
TEST(Calibration, TheDesignBeatsRandomRows) {
  SKIP_UNDER_SANITIZERS();
  const std::vector<CalibrationRow> rows = calibration_rows(rows_of(kEpyc));
  const Contributions c = contributions(models_of(kXeon), rows);
  std::vector<double> measured;
  std::vector<int> predictable;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    measured.push_back(rows[i].measured_ms);
    if (c.predictable[i]) predictable.push_back(static_cast<int>(i));
  }
  const auto median_error = [&](const std::vector<int>& chosen) {
    const Calibration cal = fit_calibration(c, measured, chosen);
    std::set<int> used(chosen.begin(), chosen.end());
    std::vector<double> e;
    for (int i : predictable) {
      if (used.count(i) == 0) e.push_back(std::abs(calibrated_ms(c, cal, i) - measured[static_cast<std::size_t>(i)]) /
                                          measured[static_cast<std::size_t>(i)]);
    }
    std::sort(e.begin(), e.end());
    return e[e.size() / 2];
  };
  const double designed = median_error(choose_design(c, 40));
  double random_sum = 0;
  std::mt19937 rng(7);
  for (int draw = 0; draw < 5; ++draw) {
    std::vector<int> pick = predictable;
    std::shuffle(pick.begin(), pick.end(), rng);
    pick.resize(40);
    random_sum += median_error(pick);
  }
  EXPECT_LT(designed, random_sum / 5);
}

}  // namespace
}  // namespace frameplan::model
