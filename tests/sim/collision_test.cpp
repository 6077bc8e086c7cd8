// Narrow phase and broad phase: manifolds, normals, depths; grid against brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "frameplan/sim/physics/broad_phase.h"
#include "frameplan/sim/physics/collision.h"
#include "frameplan/sim/random.h"

namespace frameplan::sim::physics {
namespace {

constexpr double kTol = 1e-12;

ShapeInstance sphere(Vec3 p, double r) {
  ShapeInstance s;
  s.shape = Shape::kSphere;
  s.position_m = p;
  s.radius_m = r;
  return s;
}
ShapeInstance box(Vec3 p, Vec3 he, Quat q = {}) {
  ShapeInstance s;
  s.shape = Shape::kBox;
  s.position_m = p;
  s.half_extents_m = he;
  s.rotation = q.to_mat3();
  return s;
}

TEST(Collision, SphereSphereNormalAndDepth) {
  Manifold m;
  ASSERT_TRUE(collide(sphere({0, 0, 0}, 1), sphere({1.5, 0, 0}, 1), 0, &m));
  ASSERT_EQ(m.count, 1);
  EXPECT_NEAR(m.normal.x, 1, kTol);
  EXPECT_NEAR(m.points[0].separation_m, -0.5, kTol);
  EXPECT_NEAR(m.points[0].point_m.x, 0.75, kTol);
  EXPECT_FALSE(collide(sphere({0, 0, 0}, 1), sphere({2.1, 0, 0}, 1), 0.05, &m));
  EXPECT_TRUE(collide(sphere({0, 0, 0}, 1), sphere({2.1, 0, 0}, 1), 0.2, &m));  // speculative
  EXPECT_NEAR(m.points[0].separation_m, 0.1, kTol);
}

TEST(Collision, SphereBoxFaceCornerAndInside) {
  Manifold m;
  // Sphere above the top face: normal from A (box) to B (sphere) is +y.
  ASSERT_TRUE(collide(box({0, 0, 0}, {1, 1, 1}), sphere({0.2, 1.4, 0}, 0.5), 0, &m));
  EXPECT_NEAR(m.normal.y, 1, kTol);
  EXPECT_NEAR(m.points[0].separation_m, -0.1, kTol);
  // Sphere first: the normal flips.
  ASSERT_TRUE(collide(sphere({0.2, 1.4, 0}, 0.5), box({0, 0, 0}, {1, 1, 1}), 0, &m));
  EXPECT_NEAR(m.normal.y, -1, kTol);
  // Corner region.
  ASSERT_TRUE(collide(box({0, 0, 0}, {1, 1, 1}), sphere({1.2, 1.2, 1.2}, 0.5), 0, &m));
  EXPECT_NEAR(m.normal.x, 1 / std::sqrt(3.0), 1e-9);
  EXPECT_NEAR(m.points[0].separation_m, std::sqrt(3 * 0.04) - 0.5, 1e-9);
  // Centre inside: leaves through the nearest face (+x here).
  ASSERT_TRUE(collide(box({0, 0, 0}, {1, 1, 1}), sphere({0.9, 0, 0}, 0.5), 0, &m));
  EXPECT_NEAR(m.normal.x, 1, kTol);
  EXPECT_NEAR(m.points[0].separation_m, -0.6, kTol);
}

TEST(Collision, BoxOnBoxGivesFourPointFaceManifold) {
  Manifold m;
  ASSERT_TRUE(collide(box({0, 0, 0}, {1, 0.5, 1}), box({0.1, 0.99, -0.1}, {0.5, 0.5, 0.5}), 0, &m));
  EXPECT_EQ(m.count, 4);
  EXPECT_NEAR(m.normal.y, 1, kTol);
  for (int k = 0; k < m.count; ++k) EXPECT_NEAR(m.points[k].separation_m, -0.01, 1e-9);
  // Rotated 45 degrees about the vertical: still four points, same depth.
  ASSERT_TRUE(collide(box({0, 0, 0}, {2, 0.5, 2}),
                      box({0, 0.99, 0}, {0.5, 0.5, 0.5}, Quat::from_axis_angle({0, 1, 0}, 0.785398)), 0, &m));
  EXPECT_EQ(m.count, 4);
  EXPECT_NEAR(m.normal.y, 1, 1e-9);
  // The reference face on B: the normal still points from A to B.
  ASSERT_TRUE(collide(box({0, 0.99, 0}, {0.5, 0.5, 0.5}), box({0, 0, 0}, {2, 0.5, 2}), 0, &m));
  EXPECT_NEAR(m.normal.y, -1, 1e-9);
}

TEST(Collision, BoxBoxSeparatedAndEdgeEdge) {
  Manifold m;
  EXPECT_FALSE(collide(box({0, 0, 0}, {1, 1, 1}), box({2.5, 0, 0}, {1, 1, 1}), 0.1, &m));
  // Two boxes each turned 45 degrees about perpendicular axes: their edges cross.
  const Quat qa = Quat::from_axis_angle({1, 0, 0}, 0.785398163);
  const Quat qb = Quat::from_axis_angle({0, 0, 1}, 0.785398163);
  const double gap = 2 * std::sqrt(2.0) - 0.05;  // edges 0.05 deep
  ASSERT_TRUE(collide(box({0, 0, 0}, {1, 1, 1}, qa), box({0, gap, 0}, {1, 1, 1}, qb), 0, &m));
  ASSERT_EQ(m.count, 1);
  EXPECT_NEAR(m.normal.y, 1, 1e-6);
  EXPECT_NEAR(m.points[0].separation_m, -0.05, 1e-6);
  EXPECT_NEAR(m.points[0].point_m.y, gap / 2, 1e-6);
}

TEST(Collision, BoxRestingOnFloorTouchesWithFourCorners) {
  Manifold m;
  ASSERT_TRUE(collide_wall(box({0, -49.5, 0}, {0.5, 0.5, 0.5}), 2, 50, 0.01, &m));
  EXPECT_EQ(m.count, 4);
  EXPECT_NEAR(m.normal.y, -1, kTol);
  EXPECT_FALSE(collide_wall(box({0, -49.5, 0}, {0.5, 0.5, 0.5}), 3, 50, 0.01, &m));
}

TEST(UniformGrid, FindsExactlyTheBruteForcePairs) {
  SplitMix64 rng(7);
  const std::size_t n = 600;
  std::vector<double> lo[3], hi[3];
  std::vector<std::uint8_t> stat(n);
  for (int a = 0; a < 3; ++a) { lo[a].resize(n); hi[a].resize(n); }
  for (std::size_t i = 0; i < n; ++i) {
    const bool large = i % 100 == 0;
    for (int a = 0; a < 3; ++a) {
      const double c = rng.uniform(-10, 10), e = large ? rng.uniform(2, 6) : rng.uniform(0.05, 0.6);
      lo[a][i] = c - e;
      hi[a][i] = c + e;
    }
    stat[i] = i % 7 == 0;
  }
  const AabbSoa boxes{lo[0].data(), lo[1].data(), lo[2].data(), hi[0].data(), hi[1].data(), hi[2].data(), stat.data(), n};
  std::set<std::pair<std::uint32_t, std::uint32_t>> expected;
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = i + 1; j < n; ++j) {
      bool o = !(stat[i] && stat[j]);
      for (int a = 0; a < 3; ++a) o = o && lo[a][i] <= hi[a][j] && lo[a][j] <= hi[a][i];
      if (o) expected.insert({i, j});
    }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> one_thread;
  for (int threads : {1, 2}) {
    UniformGrid grid;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    grid.find_pairs(boxes, threads, &pairs);
    const std::set<std::pair<std::uint32_t, std::uint32_t>> got(pairs.begin(), pairs.end());
    EXPECT_EQ(got.size(), pairs.size()) << "duplicates";
    EXPECT_EQ(got, expected);
    EXPECT_LT(grid.tests(), n * (n - 1) / 2);
    if (threads == 1) one_thread = pairs;
    EXPECT_EQ(pairs, one_thread) << "the order depends on the thread count";
  }
}

}  // namespace
}  // namespace frameplan::sim::physics
