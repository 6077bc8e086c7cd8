// Membership functions, norms and hedges against hand-computed values.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "frameplan/fuzzy/operators.h"
#include "frameplan/fuzzy/terms.h"

namespace frameplan::fuzzy {
namespace {

constexpr double kTol = 1e-12;  // closed forms: only rounding separates us from the value

Term make(TermShape shape, std::vector<double> p, double height = 1.0) {
  Term t;
  t.name = "t";
  t.shape = shape;
  t.parameters = std::move(p);
  t.height = height;
  return t;
}

TEST(Terms, TriangleAndShoulders) {
  const Term t = make(TermShape::kTriangle, {0, 1, 3});
  EXPECT_NEAR(membership(t, -1), 0.0, kTol);
  EXPECT_NEAR(membership(t, 0.5), 0.5, kTol);
  EXPECT_NEAR(membership(t, 1), 1.0, kTol);
  EXPECT_NEAR(membership(t, 2), 0.5, kTol);
  EXPECT_NEAR(membership(t, 3), 0.0, kTol);
  EXPECT_NEAR(membership(make(TermShape::kTriangle, {0, 1, 3}, 0.5), 2), 0.25, kTol);
  // Zero-width left side: 1 at the peak, a vertical edge there.
  const Term shoulder = make(TermShape::kTriangle, {1, 1, 3});
  EXPECT_NEAR(membership(shoulder, 1), 1.0, kTol);
  EXPECT_NEAR(membership(shoulder, 0.999), 0.0, kTol);
  EXPECT_NEAR(membership(make(TermShape::kTriangle, {-INFINITY, 1, 3}), -1e300), 1.0, kTol);
}

TEST(Terms, TrapezoidRectangleRamp) {
  const Term t = make(TermShape::kTrapezoid, {0, 1, 2, 4});
  EXPECT_NEAR(membership(t, 0.25), 0.25, kTol);
  EXPECT_NEAR(membership(t, 1.5), 1.0, kTol);
  EXPECT_NEAR(membership(t, 3), 0.5, kTol);
  EXPECT_NEAR(membership(t, 4.5), 0.0, kTol);
  const Term r = make(TermShape::kRectangle, {1, 2});
  EXPECT_NEAR(membership(r, 1), 1.0, kTol);
  EXPECT_NEAR(membership(r, 2.01), 0.0, kTol);
  EXPECT_NEAR(membership(make(TermShape::kRamp, {1, 3}), 2.5), 0.75, kTol);
  EXPECT_NEAR(membership(make(TermShape::kRamp, {3, 1}), 2.5), 0.25, kTol);
  EXPECT_NEAR(membership(make(TermShape::kRamp, {3, 1}), 0), 1.0, kTol);
}

TEST(Terms, SmoothShapes) {
  EXPECT_NEAR(membership(make(TermShape::kGaussian, {1, 2}), 3), std::exp(-0.5), kTol);
  const Term gp = make(TermShape::kGaussianProduct, {1, 1, 3, 2});
  EXPECT_NEAR(membership(gp, 2), 1.0, kTol);
  EXPECT_NEAR(membership(gp, 0), std::exp(-0.5), kTol);
  EXPECT_NEAR(membership(gp, 5), std::exp(-0.5), kTol);
  EXPECT_NEAR(membership(make(TermShape::kBell, {0, 2, 1}), 2), 0.5, kTol);
  EXPECT_NEAR(membership(make(TermShape::kSigmoid, {1, 2}), 1), 0.5, kTol);
  EXPECT_NEAR(membership(make(TermShape::kSigmoid, {1, 2}), 2), 1.0 / (1.0 + std::exp(-2.0)), kTol);
  const double a = 1.0 / (1.0 + std::exp(-10.0 * (2 - 1))), b = 1.0 / (1.0 + std::exp(-10.0 * (2 - 3)));
  EXPECT_NEAR(membership(make(TermShape::kSigmoidDifference, {1, 10, 10, 3}), 2), std::abs(a - b), kTol);
  const double c = 1.0 / (1.0 + std::exp(10.0 * (2 - 3)));
  EXPECT_NEAR(membership(make(TermShape::kSigmoidProduct, {1, 10, -10, 3}), 2), a * c, kTol);
  EXPECT_NEAR(membership(make(TermShape::kSShape, {0, 4}), 1), 0.125, kTol);
  EXPECT_NEAR(membership(make(TermShape::kSShape, {0, 4}), 3), 0.875, kTol);
  EXPECT_NEAR(membership(make(TermShape::kZShape, {0, 4}), 1), 0.875, kTol);
  EXPECT_NEAR(membership(make(TermShape::kPiShape, {0, 4, 6, 10}), 1), 0.125, kTol);
  EXPECT_NEAR(membership(make(TermShape::kPiShape, {0, 4, 6, 10}), 5), 1.0, kTol);
  EXPECT_NEAR(membership(make(TermShape::kCosine, {0, 4}), 1), 0.5, kTol);
  EXPECT_NEAR(membership(make(TermShape::kCosine, {0, 4}), 3), 0.0, kTol);
  EXPECT_NEAR(membership(make(TermShape::kConcave, {1, 2}), 0), 1.0 / 3.0, kTol);
  EXPECT_NEAR(membership(make(TermShape::kConcave, {2, 1}), 3), 1.0 / 3.0, kTol);
  EXPECT_NEAR(membership(make(TermShape::kSpike, {1, 10}), 1.5), std::exp(-0.5), kTol);
}

TEST(Terms, PointListsAndSingletons) {
  const Term d = make(TermShape::kDiscrete, {1, 0.2, 2, 1, 3, 0.4});
  EXPECT_NEAR(membership(d, 0), 0.2, kTol);  // flat outside, as IEC 61131-7 and fuzzylite
  EXPECT_NEAR(membership(d, 1.5), 0.6, kTol);
  EXPECT_NEAR(membership(d, 2.5), 0.7, kTol);
  EXPECT_NEAR(membership(d, 9), 0.4, kTol);
  const Term s = make(TermShape::kSingleton, {0.5});
  EXPECT_EQ(membership(s, 0.5), 1.0);
  EXPECT_EQ(membership(s, 0.5000001), 0.0);
}

TEST(Terms, ChecksParameterOrder) {
  EXPECT_FALSE(check_term(make(TermShape::kTriangle, {2, 1, 3})).empty());
  EXPECT_FALSE(check_term(make(TermShape::kTrapezoid, {0, 2, 1, 3})).empty());
  EXPECT_FALSE(check_term(make(TermShape::kGaussian, {0, 0})).empty());
  EXPECT_FALSE(check_term(make(TermShape::kDiscrete, {1, 0, 0, 1})).empty());
  EXPECT_FALSE(check_term(make(TermShape::kTriangle, {0, 1})).empty());
  EXPECT_TRUE(check_term(make(TermShape::kTriangle, {0, 0, 0})).empty());
}

TEST(Norms, TNormsByHand) {
  const double a = 0.6, b = 0.7;
  EXPECT_NEAR(compute(TNorm::kMinimum, a, b), 0.6, kTol);
  EXPECT_NEAR(compute(TNorm::kAlgebraicProduct, a, b), 0.42, kTol);
  EXPECT_NEAR(compute(TNorm::kBoundedDifference, a, b), 0.3, kTol);
  EXPECT_NEAR(compute(TNorm::kDrasticProduct, a, b), 0.0, kTol);
  EXPECT_NEAR(compute(TNorm::kDrasticProduct, 1.0, b), 0.7, kTol);
  EXPECT_NEAR(compute(TNorm::kEinsteinProduct, a, b), 0.42 / (2 - (1.3 - 0.42)), kTol);
  EXPECT_NEAR(compute(TNorm::kHamacherProduct, a, b), 0.42 / (1.3 - 0.42), kTol);
  EXPECT_NEAR(compute(TNorm::kHamacherProduct, 0.0, 0.0), 0.0, kTol);
  EXPECT_NEAR(compute(TNorm::kNilpotentMinimum, a, b), 0.6, kTol);
  EXPECT_NEAR(compute(TNorm::kNilpotentMinimum, 0.3, 0.6), 0.0, kTol);
}

TEST(Norms, SNormsByHand) {
  const double a = 0.6, b = 0.7;
  EXPECT_NEAR(compute(SNorm::kMaximum, a, b), 0.7, kTol);
  EXPECT_NEAR(compute(SNorm::kAlgebraicSum, a, b), 0.88, kTol);
  EXPECT_NEAR(compute(SNorm::kBoundedSum, a, b), 1.0, kTol);
  EXPECT_NEAR(compute(SNorm::kDrasticSum, a, b), 1.0, kTol);
  EXPECT_NEAR(compute(SNorm::kDrasticSum, 0.0, b), 0.7, kTol);
  EXPECT_NEAR(compute(SNorm::kEinsteinSum, a, b), 1.3 / 1.42, kTol);
  EXPECT_NEAR(compute(SNorm::kHamacherSum, a, b), (1.3 - 0.84) / (1 - 0.42), kTol);
  EXPECT_NEAR(compute(SNorm::kNilpotentMaximum, 0.2, 0.3), 0.3, kTol);
  EXPECT_NEAR(compute(SNorm::kNilpotentMaximum, a, b), 1.0, kTol);
  EXPECT_NEAR(compute(SNorm::kNormalizedSum, 0.2, 0.3), 0.5, kTol);
  EXPECT_NEAR(compute(SNorm::kNormalizedSum, a, b), 1.0, kTol);
  EXPECT_NEAR(compute(SNorm::kUnboundedSum, a, b), 1.3, kTol);
}

TEST(Norms, NamesBothWays) {
  for (int i = 0; i < kTNormCount; ++i) {
    const auto n = static_cast<TNorm>(i);
    EXPECT_EQ(parse_tnorm(fcl_name(n)), n);
  }
  for (int i = 0; i < kSNormCount; ++i) {
    const auto n = static_cast<SNorm>(i);
    EXPECT_EQ(parse_snorm(fcl_name(n)), n);
  }
  EXPECT_EQ(parse_tnorm("AlgebraicProduct"), TNorm::kAlgebraicProduct);
  EXPECT_EQ(parse_snorm("einsteinsum"), SNorm::kEinsteinSum);
  EXPECT_EQ(parse_defuzzifier("COGS"), Defuzzifier::kWeightedAverage);
  EXPECT_EQ(parse_defuzzifier("Bisector"), Defuzzifier::kBisector);
  EXPECT_FALSE(parse_tnorm("MAX").has_value());
}

TEST(Hedges, ByHand) {
  EXPECT_NEAR(apply_hedge(Hedge::kNot, 0.3), 0.7, kTol);
  EXPECT_NEAR(apply_hedge(Hedge::kVery, 0.3), 0.09, kTol);
  EXPECT_NEAR(apply_hedge(Hedge::kSomewhat, 0.25), 0.5, kTol);
  EXPECT_NEAR(apply_hedge(Hedge::kExtremely, 0.25), 0.125, kTol);
  EXPECT_NEAR(apply_hedge(Hedge::kExtremely, 0.75), 0.875, kTol);
  EXPECT_NEAR(apply_hedge(Hedge::kSeldom, 0.32), 0.4, kTol);
  EXPECT_NEAR(apply_hedge(Hedge::kSeldom, 0.68), 0.6, kTol);
}

}  // namespace
}  // namespace frameplan::fuzzy
