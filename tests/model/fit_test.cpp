#include "frameplan/model/fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "frameplan/model/cross_validation.h"
#include "synthetic_rows.h"

namespace frameplan::model {
namespace {

using test_rows::form_of;

Observation obs(double lights, double pixels, double ms, double polygons = 0) {
  Observation o;
  o[Feature::kLights] = lights;
  o[Feature::kDynamicLights] = lights;
  o[Feature::kPixels] = pixels;
  o[Feature::kPolygons] = polygons;
  o.frame_ms = ms;
  return o;
}

double theta_of(const FitResult& r, const std::string& name) {
  for (std::size_t k = 0; k < r.terms.size(); ++k) {
    if (r.terms[k].name == name) return r.theta[k];
  }
  return -1;
}

bool has_note(const FitResult& r, const std::string& fragment) {
  for (const auto& n : r.notes) {
    if (n.find(fragment) != std::string::npos) return true;
  }
  return false;
}

// Stencil-volume-like truth: 0.8 ms base + 0.05 ms per light + 4e-8 ms per light-pixel.
std::vector<Observation> volumes_truth() {
  std::vector<Observation> rows;
  for (int l = 1; l <= 16; ++l) {
    for (double px : {640.0 * 360, 1280.0 * 720, 1920.0 * 1080}) {
      rows.push_back(obs(l, px, 0.8 + 0.05 * l + 4e-8 * l * px));
    }
  }
  return rows;
}

TEST(BasisTerm, ParsesProductsAndPowers) {
  const BasisTerm t = parse_basis_term("lights*pixels");
  ASSERT_EQ(t.factors.size(), 2u);
  EXPECT_DOUBLE_EQ(t.evaluate(obs(3, 10, 0)), 30);
  EXPECT_DOUBLE_EQ(parse_basis_term("lights^2").evaluate(obs(3, 0, 0)), 9);
  EXPECT_DOUBLE_EQ(parse_basis_term("1").evaluate(obs(3, 0, 0)), 1);
  EXPECT_THROW(parse_basis_term("lamps"), std::invalid_argument);
  EXPECT_THROW(parse_basis_term("lights^0"), std::invalid_argument);
}

TEST(Fit, RecoversExactCoefficients) {
  const auto rows = volumes_truth();
  const FitResult r = fit(form_of({"1", "lights", "lights*pixels"}), rows);
  ASSERT_EQ(r.status, FitResult::Status::kOk) << r.brief();
  EXPECT_NEAR(theta_of(r, "1"), 0.8, 0.8 * 1e-6);
  EXPECT_NEAR(theta_of(r, "lights"), 0.05, 0.05 * 1e-6);
  EXPECT_NEAR(theta_of(r, "lights*pixels"), 4e-8, 4e-8 * 1e-6);
  const Prediction p = predict(r, obs(10, 1000.0 * 1000, 0));
  EXPECT_NEAR(p.frame_ms, 0.8 + 0.5 + 0.4, 1e-6);
  EXPECT_LE(p.low_ms, p.frame_ms);
  EXPECT_GE(p.high_ms, p.frame_ms);
}

TEST(Fit, CoefficientsStayNonNegative) {
  // Truth has a negative slope; the fit must not go below zero and must not predict < 0.
  std::vector<Observation> rows;
  for (int l = 1; l <= 10; ++l) rows.push_back(obs(l, 1, 5.0 - 0.3 * l));
  const FitResult r = fit(form_of({"1", "lights"}), rows);
  ASSERT_TRUE(r.usable());
  for (double t : r.theta) EXPECT_GE(t, 0);
  EXPECT_GE(predict(r, obs(100, 1, 0)).frame_ms, 0);
}

TEST(FitHardCases, CollinearTermsAreDroppedAndNamed) {
  // lights and dynamic_lights are the same column here.
  const auto rows = volumes_truth();
  const FitResult r = fit(form_of({"1", "lights", "dynamic_lights", "lights*pixels"}), rows);
  ASSERT_EQ(r.status, FitResult::Status::kReduced) << r.brief();
  EXPECT_EQ(r.terms.size(), 3u);
  EXPECT_TRUE(has_note(r, "linearly dependent")) << r.brief();
  EXPECT_NEAR(predict(r, obs(10, 1e6, 0)).frame_ms, 1.7, 1e-6);
}

TEST(FitHardCases, OnePointOnly) {
  const std::vector<Observation> rows = {obs(4, 1e6, 2.5)};
  const FitResult r = fit(form_of({"1", "lights", "lights*pixels"}), rows);
  ASSERT_TRUE(r.usable()) << r.brief();
  EXPECT_EQ(r.terms.size(), 1u);
  EXPECT_TRUE(has_note(r, "fewer rows")) << r.brief();
  EXPECT_TRUE(has_note(r, "no degrees of freedom")) << r.brief();
  const Prediction p = predict(r, rows[0]);
  EXPECT_NEAR(p.frame_ms, 2.5, 2.5 * 1e-9);
  EXPECT_TRUE(std::isfinite(p.low_ms) && std::isfinite(p.high_ms));
  EXPECT_LT(p.low_ms, 2.5);
  EXPECT_GT(p.high_ms, 2.5);
}

TEST(FitHardCases, ZeroAndNegativeTimesAreDropped) {
  auto rows = volumes_truth();
  rows.push_back(obs(3, 1e6, 0));
  rows.push_back(obs(3, 1e6, -1));
  const FitResult r = fit(form_of({"1", "lights", "lights*pixels"}), rows);
  EXPECT_EQ(r.rows_used, 48);
  EXPECT_TRUE(has_note(r, "2 rows with zero or negative time dropped")) << r.brief();
  EXPECT_NEAR(theta_of(r, "lights"), 0.05, 1e-7);
}

TEST(FitHardCases, NanRowsAreDropped) {
  auto rows = volumes_truth();
  rows.push_back(obs(3, NAN, 1));
  rows.push_back(obs(3, 1e6, NAN));
  rows.push_back(obs(INFINITY, 1e6, 1));
  const FitResult r = fit(form_of({"1", "lights", "lights*pixels"}), rows);
  EXPECT_EQ(r.rows_used, 48);
  EXPECT_TRUE(has_note(r, "3 rows with NaN")) << r.brief();
  for (double t : r.theta) EXPECT_TRUE(std::isfinite(t));
}

TEST(FitHardCases, TenOrdersOfMagnitudeBetweenTerms) {
  // 1 ms constant beside particles*pixels ~ 1e13 with a 1e-13 coefficient.
  std::vector<Observation> rows;
  for (double particles : {1e5, 3e5, 1e6}) {
    for (double px : {1e6, 4e6, 1e7}) {
      Observation o;
      o[Feature::kParticles] = particles;
      o[Feature::kPixels] = px;
      o.frame_ms = 1.0 + 1e-13 * particles * px;
      rows.push_back(o);
    }
  }
  const FitResult r = fit(form_of({"1", "particles*pixels"}), rows);
  ASSERT_EQ(r.status, FitResult::Status::kOk) << r.brief();
  EXPECT_NEAR(theta_of(r, "1"), 1.0, 1e-6);
  EXPECT_NEAR(theta_of(r, "particles*pixels"), 1e-13, 1e-19);
}

TEST(FitHardCases, ConstantTermBesideInterceptIsDropped) {
  // Every row has 8 lights: "lights" is constant, so it cannot be told from "1".
  std::vector<Observation> rows;
  for (double px : {1e5, 5e5, 1e6, 2e6}) rows.push_back(obs(8, px, 1 + 1e-6 * px));
  const FitResult r = fit(form_of({"1", "lights", "pixels"}), rows);
  EXPECT_EQ(r.status, FitResult::Status::kReduced);
  EXPECT_EQ(r.terms.size(), 2u);
  EXPECT_NEAR(predict(r, obs(8, 3e6, 0)).frame_ms, 4.0, 1e-6);
}

TEST(FitHardCases, AllZeroTermIsDropped) {
  const auto rows = volumes_truth();  // polygons are 0 throughout
  const FitResult r = fit(form_of({"1", "lights", "lights*pixels", "polygons"}), rows);
  EXPECT_TRUE(has_note(r, "'polygons' dropped: zero on every row")) << r.brief();
}

TEST(FitHardCases, NoRowsIsRefusedWithoutNaN) {
  const FitResult r = fit(form_of({"1"}), std::vector<Observation>{obs(1, 1, NAN)});
  EXPECT_EQ(r.status, FitResult::Status::kRefused);
  EXPECT_TRUE(has_note(r, "refused")) << r.brief();
  const Prediction p = predict(r, obs(1, 1, 0));
  EXPECT_EQ(p.frame_ms, 0);
  EXPECT_FALSE(std::isnan(p.low_ms) || std::isnan(p.high_ms));
}

TEST(Fit, HuberResistsAnOutlier) {
  auto rows = volumes_truth();
  rows[10].frame_ms *= 10;  // one wild repetition
  const FitResult robust = fit(form_of({"1", "lights", "lights*pixels"}), rows);
  FitOptions squared;
  squared.loss = FitOptions::Loss::kSquared;
  const FitResult plain = fit(form_of({"1", "lights", "lights*pixels"}), rows, squared);
  const auto clean = volumes_truth();
  double worst_robust = 0, worst_plain = 0;
  for (std::size_t i = 0; i < clean.size(); ++i) {
    if (i == 10) continue;
    const double y = clean[i].frame_ms;
    worst_robust = std::max(worst_robust, std::fabs(predict(robust, clean[i]).frame_ms - y) / y);
    worst_plain = std::max(worst_plain, std::fabs(predict(plain, clean[i]).frame_ms - y) / y);
  }
  EXPECT_LT(worst_robust, 0.02);
  EXPECT_GT(worst_plain, worst_robust);
}

TEST(Fit, CovarianceMatchesTheNormalEquations) {
  // With squared loss, Cov = s^2 (A^T A)^-1 in scaled units; check the unscaled variance
  // of a one-term model analytically: y = theta x, weights 1/(f y).
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 0.03);
  std::vector<Observation> rows;
  for (int l = 1; l <= 20; ++l) rows.push_back(obs(l, 0, 0.5 * l * (1 + noise(rng))));
  FitOptions o;
  o.loss = FitOptions::Loss::kSquared;
  const FitResult r = fit(form_of({"lights"}), rows, o);
  ASSERT_EQ(r.terms.size(), 1u);
  double ata = 0, rss = 0;
  for (const auto& row : rows) {
    const double s = o.relative_floor * row.frame_ms;
    const double a = row[Feature::kLights] / s;
    ata += a * a;
    const double res = (r.theta[0] * row[Feature::kLights] - row.frame_ms) / s;
    rss += res * res;
  }
  const double expected = (rss / 19) / ata;
  EXPECT_NEAR(r.covariance[0], expected, expected * 1e-6);
}

TEST(Fit, NinetyPercentIntervalsAreCalibrated) {
  // 5% multiplicative noise. A single training set's residual scale is itself an estimate
  // (about +-9% at 60 rows), so one set's coverage wanders; averaged over 100 training
  // sets of 60 rows with 100 held-out draws each, the share inside the 90% interval must
  // lie in [0.87, 0.93] (the binomial spread of 10000 draws is 0.003).
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0, 0.05);
  std::uniform_int_distribution<int> lights(1, 16);
  const double pixels[] = {0.5e6, 1e6, 2e6};
  std::uniform_int_distribution<int> pick(0, 2);
  auto draw = [&](int l, double px) {
    return obs(l, px, (0.8 + 0.05 * l + 4e-8 * l * px) * (1 + noise(rng)));
  };
  int inside = 0, total = 0;
  for (int set = 0; set < 100; ++set) {
    std::vector<Observation> train;
    for (int l = 1; l <= 15; ++l) {
      for (double px : pixels) train.push_back(draw(l, px));
      train.push_back(draw(l, pixels[pick(rng)]));
    }
    const FitResult r = fit(form_of({"1", "lights", "lights*pixels"}), train);
    ASSERT_EQ(r.status, FitResult::Status::kOk) << r.brief();
    for (int t = 0; t < 100; ++t) {
      const Observation o = draw(lights(rng), pixels[pick(rng)]);
      const Prediction p = predict(r, o);
      inside += (p.low_ms <= o.frame_ms && o.frame_ms <= p.high_ms) ? 1 : 0;
      ++total;
    }
  }
  const double coverage = inside / static_cast<double>(total);
  EXPECT_GE(coverage, 0.87);
  EXPECT_LE(coverage, 0.93);
}

// An increment fitted over a known offset (the base frame): the terms explain only the
// remainder, and the interval's scatter is relative to the whole frame.
TEST(FitOffset, FitsTheRemainderOverTheOffset) {
  std::vector<Observation> rows;
  for (int l = 1; l <= 16; ++l) {
    for (double px : {57600.0, 230400.0}) {
      Observation o = obs(l, px, 0);
      o.offset_ms = 0.5 + 4e-6 * l * px;  // the base
      o.frame_ms = o.offset_ms + 0.1 * l + 1e-6 * l * px;
      rows.push_back(o);
    }
  }
  const FitResult r = fit(form_of({"1", "lights", "lights*pixels"}), rows);
  ASSERT_TRUE(r.usable()) << r.brief();
  EXPECT_NEAR(theta_of(r, "1"), 0, 1e-6);
  EXPECT_NEAR(theta_of(r, "lights"), 0.1, 1e-6);
  EXPECT_NEAR(theta_of(r, "lights*pixels"), 1e-6, 1e-11);
  Observation q = obs(6, 100000, 0);
  const Prediction alone = predict(r, q);
  q.offset_ms = 100;  // a large base widens the scatter, not the cost
  const Prediction over = predict(r, q);
  EXPECT_NEAR(alone.frame_ms, 0.6 + 0.6, 1e-6);
  EXPECT_NEAR(over.frame_ms, alone.frame_ms, 1e-12);
  EXPECT_GT(over.high_ms - over.low_ms, alone.high_ms - alone.low_ms);
}

// Where the offset alone exceeds every frame, the increment is zero, never negative.
TEST(FitOffset, OffsetAboveTheFrameGivesAZeroIncrementNotANegativeOne) {
  std::vector<Observation> rows;
  for (int l = 1; l <= 8; ++l) {
    Observation o = obs(l, 57600, 1.0 + 0.1 * l);
    o.offset_ms = 2.0 + 0.2 * l;
    rows.push_back(o);
  }
  const FitResult r = fit(form_of({"1", "lights"}), rows);
  ASSERT_TRUE(r.usable()) << r.brief();
  for (double t : r.theta) {
    EXPECT_TRUE(std::isfinite(t));
    EXPECT_GE(t, 0);
  }
  const Prediction p = predict(r, rows[3]);
  EXPECT_GE(p.frame_ms, 0);
  EXPECT_LE(p.frame_ms, 1e-9);
  EXPECT_GE(p.low_ms, 0);
  EXPECT_FALSE(std::isnan(p.high_ms));
}

TEST(FitOffset, NegativeOrNanOffsetRowsAreDroppedAndSaid) {
  auto rows = volumes_truth();
  rows[0].offset_ms = -1;
  rows[1].offset_ms = NAN;
  const FitResult r = fit(form_of({"1", "lights", "lights*pixels"}), rows);
  EXPECT_EQ(r.rows_used, 46);
  EXPECT_TRUE(has_note(r, "2 rows with NaN, infinite or negative values dropped")) << r.brief();
}

// A composed hold-out: each fold refits the base too, and judges the whole frame.
TEST(CrossValidation, OnBaseJudgesTheComposedFrame) {
  std::vector<Observation> base, variant;
  for (int l : {1, 2, 4, 8, 16}) {
    for (double px : {57600.0, 230400.0}) {
      Observation b = obs(l, px, 0.5 + 4e-6 * l * px);
      b.group = "lights=" + std::to_string(l);
      base.push_back(b);
      Observation v = b;
      v.frame_ms = b.frame_ms + 0.2 * l;
      variant.push_back(v);
    }
  }
  const CvResult cv = cross_validate_on_base(form_of({"1", "lights"}), variant,
                                             form_of({"1", "lights*pixels"}), base);
  EXPECT_EQ(cv.folds, 5);
  EXPECT_EQ(cv.predictions, 10);
  EXPECT_LT(cv.p95_abs_rel_error, 1e-6);
  ASSERT_EQ(cv.row_index.size(), 10u);
  ASSERT_EQ(cv.inside90.size(), 10u);
  // A base that cannot follow the lights leaves the composed frame wrong, and it shows.
  const CvResult bad =
      cross_validate_on_base(form_of({"1", "lights"}), variant, form_of({"1"}), base);
  EXPECT_GT(bad.median_abs_rel_error, 0.05);
}

TEST(FitOffset, WithoutTermsTakesOutTheTermAndItsCovariance) {
  std::vector<Observation> rows;
  for (int l : {1, 2, 4, 8}) {
    for (double px : {1e4, 4e4, 9e4}) rows.push_back(obs(l, px, 0.3 + 2e-6 * px + 1e-6 * l * px));
  }
  const FitResult all = fit(form_of({"1", "pixels", "lights*pixels"}), rows);
  ASSERT_EQ(all.terms.size(), 3u);
  const std::vector<std::string> names = {"lights*pixels", "not a term"};
  const FitResult rest = without_terms(all, names);
  ASSERT_EQ(rest.terms.size(), 2u);
  EXPECT_EQ(rest.terms[0].name, "1");
  EXPECT_EQ(rest.terms[1].name, "pixels");
  EXPECT_EQ(rest.theta[1], all.theta[1]);
  ASSERT_EQ(rest.covariance.size(), 4u);
  EXPECT_EQ(rest.covariance[0 * 2 + 1], all.covariance[0 * 3 + 1]);
  EXPECT_EQ(rest.covariance[1 * 2 + 1], all.covariance[1 * 3 + 1]);
  // The rest of the work: the frame without its per-light shading.
  const Observation x = obs(4, 4e4, 0);
  EXPECT_NEAR(predict(rest, x).frame_ms, 0.3 + 2e-6 * 4e4, 1e-6);
  EXPECT_EQ(without_terms(all, {}).terms.size(), 3u);
}

// A variant that shades the lights more cheaply than the base (its own light passes
// instead of the base's) is below the base frame: an increment over the whole base cannot
// follow it, one over the base without its per-light shading can.
TEST(CrossValidation, OnBaseWithReplacedTermsFollowsACheaperLightPass) {
  std::vector<Observation> base, variant;
  for (int l : {1, 2, 4, 8, 16}) {
    for (double px : {57600.0, 230400.0}) {
      Observation b = obs(l, px, 0.5 + 1e-6 * px + 4e-6 * l * px);
      b.group = "lights=" + std::to_string(l);
      base.push_back(b);
      Observation v = b;
      v.frame_ms = 0.5 + 1e-6 * px + 1.5e-6 * l * px + 0.1;
      variant.push_back(v);
    }
  }
  const ModelForm base_form = form_of({"1", "pixels", "lights*pixels"});
  const ModelForm form = form_of({"1", "lights*pixels"});
  const std::vector<std::string> replaced = {"lights*pixels"};
  const CvResult cheaper = cross_validate_on_base(form, variant, base_form, base, {}, 1, replaced);
  EXPECT_EQ(cheaper.folds, 5);
  EXPECT_LT(cheaper.p95_abs_rel_error, 1e-4);
  const CvResult over_whole = cross_validate_on_base(form, variant, base_form, base);
  EXPECT_GT(over_whole.median_abs_rel_error, 0.3);
}

TEST(StudentT, KnownQuantiles) {
  // Two-sided 95%: t(1) = 12.7062, t(10) = 2.2281; 90%: t(5) = 2.0150; large dof -> 1.96.
  EXPECT_NEAR(student_t_quantile(0.95, 1), 12.7062, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.95, 10), 2.2281, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.90, 5), 2.0150, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.95, 100000), 1.95997, 1e-4);
  EXPECT_NEAR(student_t_quantile(0.95, 0), 1.95996, 1e-4);
}

}  // namespace
}  // namespace frameplan::model

namespace frameplan::model {
namespace {

TEST(CrossValidation, HoldsOutWholeGroupsAndPicksTheTrueForm) {
  // Truth: per-light fill (lights*pixels) plus a base. A form without the fill term must
  // lose on held-out light counts; the over-complete form must not win on ties.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<Observation> rows;
  for (int l = 1; l <= 16; ++l) {
    for (double px : {0.25e6, 1e6, 2e6}) {
      Observation o;
      o[Feature::kLights] = l;
      o[Feature::kPixels] = px;
      o.frame_ms = (0.5 + 3e-8 * l * px) * (1 + noise(rng));
      o.group = "lights=" + std::to_string(l);
      rows.push_back(o);
    }
  }
  std::vector<ModelForm> candidates(2);
  candidates[0].terms = {parse_basis_term("1"), parse_basis_term("lights")};
  candidates[1].terms = {parse_basis_term("1"), parse_basis_term("lights*pixels")};
  const FormChoice choice = choose_form(candidates, rows);
  ASSERT_EQ(choice.index, 1);
  const CvResult& cv = choice.results[1];
  EXPECT_EQ(cv.folds, 16);
  EXPECT_EQ(cv.predictions, 48);
  EXPECT_LT(cv.median_abs_rel_error, 0.02);
  EXPECT_GT(choice.results[0].median_abs_rel_error, 0.1);
}

TEST(CrossValidation, OneGroupHasNothingToHoldOut) {
  std::vector<Observation> rows(3);
  for (int i = 0; i < 3; ++i) {
    rows[i][Feature::kLights] = i + 1;
    rows[i].frame_ms = i + 1;
    rows[i].group = "all";
  }
  ModelForm f;
  f.terms = {parse_basis_term("lights")};
  EXPECT_EQ(cross_validate(f, rows).folds, 0);
  std::vector<ModelForm> forms = {f};
  EXPECT_EQ(choose_form(forms, rows).index, -1);
}

}  // namespace
}  // namespace frameplan::model

namespace frameplan::model {
namespace {

// The fit records each kept term's range over its rows; a prediction's distance beyond them
// is counted in doublings of a term past its largest (or below its smallest) fitted value.
TEST(FitExtrapolation, RangesAreTheRowsAndDistanceIsInDoublings) {
  std::vector<Observation> rows;
  for (double l : {1.0, 2.0, 4.0, 8.0}) {
    for (double px : {1e5, 2e5, 4e5}) rows.push_back(obs(l, px, 0.5 + 1e-6 * l * px));
  }
  const FitResult r = fit(form_of({"1", "lights*pixels"}), rows);
  ASSERT_TRUE(r.usable());
  ASSERT_EQ(r.term_min.size(), r.terms.size());
  for (std::size_t k = 0; k < r.terms.size(); ++k) {
    if (r.terms[k].name == "lights*pixels") {
      EXPECT_DOUBLE_EQ(r.term_min[k], 1e5);
      EXPECT_DOUBLE_EQ(r.term_max[k], 8 * 4e5);
    } else {
      EXPECT_DOUBLE_EQ(r.term_min[k], 1);
      EXPECT_DOUBLE_EQ(r.term_max[k], 1);
    }
  }
  EXPECT_DOUBLE_EQ(extrapolation_doublings(r, obs(8, 4e5, 0)), 0);   // the grid's corner
  EXPECT_DOUBLE_EQ(extrapolation_doublings(r, obs(3, 3e5, 0)), 0);   // inside, off the grid
  EXPECT_NEAR(extrapolation_doublings(r, obs(16, 4e5, 0)), 1, 1e-12);
  EXPECT_NEAR(extrapolation_doublings(r, obs(16, 8e5, 0)), 2, 1e-12);
  EXPECT_NEAR(extrapolation_doublings(r, obs(1, 2.5e4, 0)), 2, 1e-12);  // below the smallest
  // Without recorded ranges (a file written before) nothing is extrapolation.
  FitResult old = r;
  old.term_min.clear();
  old.term_max.clear();
  EXPECT_EQ(extrapolation_doublings(old, obs(64, 8e6, 0)), 0);
  // Dropping a term drops its range with it.
  const std::vector<std::string> drop = {"1"};
  const FitResult less = without_terms(r, drop);
  ASSERT_EQ(less.term_min.size(), 1u);
  EXPECT_NEAR(extrapolation_doublings(less, obs(16, 4e5, 0)), 1, 1e-12);
}

}  // namespace
}  // namespace frameplan::model
