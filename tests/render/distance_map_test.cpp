// The shadow maps' fitting (render/src/shadows/distance_map.h), GL-free: whatever the
// casters and the light, every point of every caster falls inside the view its direction
// from the light is looked up in, so fitting never clips a caster out of its map.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>

#include "shadows/distance_map.h"

namespace frameplan::render::shadows {
namespace {

// The layer a lookup in direction `d` reads (the GLSL lookup's rule), or -1.
int layer_of(const DistanceViews& v, glm::vec3 d) {
  if (v.single) return 0;
  const glm::vec3 a = glm::abs(d);
  const int face = (a.x >= a.y && a.x >= a.z) ? (d.x >= 0 ? 0 : 1)
                   : (a.y >= a.z)             ? (d.y >= 0 ? 2 : 3)
                                              : (d.z >= 0 ? 4 : 5);
  return v.face_layer[face];
}

// Points on the sphere's surface, evenly spread (a Fibonacci lattice).
std::vector<glm::vec3> surface_points(const glm::vec4& s, int n) {
  std::vector<glm::vec3> out;
  for (int i = 0; i < n; ++i) {
    const float z = 1.0f - 2.0f * (static_cast<float>(i) + 0.5f) / static_cast<float>(n);
    const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
    const float phi = 2.39996323f * static_cast<float>(i);
    out.push_back(glm::vec3(s) + s.w * glm::vec3(r * std::cos(phi), r * std::sin(phi), z));
  }
  return out;
}

// Every surface point projects inside its view (NDC within a hair of [-1, 1], in front).
void expect_casters_inside(const DistanceViews& v, glm::vec3 light,
                           const std::vector<glm::vec4>& spheres, const char* what) {
  int outside = 0;
  for (const glm::vec4& s : spheres) {
    for (const glm::vec3& p : surface_points(s, 200)) {
      const glm::vec3 d = p - light;
      if (glm::length(d) < 1e-3f) continue;
      const int layer = layer_of(v, d);
      if (layer < 0 || layer >= v.layers) {
        ++outside;
        continue;
      }
      const glm::vec4 clip = v.view_proj[layer] * glm::vec4(light + glm::normalize(d), 1.0f);
      const float eps = 1e-4f;
      if (!(clip.w > 0.0f) || std::abs(clip.x / clip.w) > 1.0f + eps ||
          std::abs(clip.y / clip.w) > 1.0f + eps) {
        ++outside;
      }
    }
  }
  EXPECT_EQ(outside, 0) << what << ": caster points outside the views they are looked up in";
}

TEST(DistanceMapFit, LightInsideACasterGetsTheWholeCube) {
  const glm::vec3 light(1, 2, 3);
  const std::vector<glm::vec4> spheres = {{1.5f, 2.0f, 3.0f, 4.0f}};
  const DistanceViews v = fit_distance_views(light, spheres, 512, true, 0.05f, 400.0f);
  EXPECT_FALSE(v.single);
  EXPECT_EQ(v.layers, 6);
  expect_casters_inside(v, light, spheres, "light inside");
}

TEST(DistanceMapFit, SmallFarCasterGetsOneViewItFills) {
  const glm::vec3 light(46, 46, 46);
  const std::vector<glm::vec4> spheres = {{-38, -46, -38, 4}};
  const DistanceViews v = fit_distance_views(light, spheres, 512, true, 0.05f, 400.0f);
  ASSERT_TRUE(v.single);
  ASSERT_EQ(v.layers, 1);
  expect_casters_inside(v, light, spheres, "far caster");
  // The caster spans most of the view: the map's texels go to it (the margin is a texel
  // and a half a side, and the view is a square around a round projection).
  float lo = 1, hi = -1;
  for (const glm::vec3& p : surface_points(spheres[0], 400)) {
    const glm::vec4 clip = v.view_proj[0] * glm::vec4(p, 1.0f);
    lo = std::min(lo, clip.x / clip.w);
    hi = std::max(hi, clip.x / clip.w);
  }
  EXPECT_GT(hi - lo, 1.9f);
}

TEST(DistanceMapFit, UnfittedIsSixWholeFacesAndNoCastersNoViews) {
  const std::vector<glm::vec4> spheres = {{0, 0, 10, 1}};
  const DistanceViews whole = fit_distance_views({0, 0, 0}, spheres, 256, false, 0.05f, 400.0f);
  EXPECT_EQ(whole.layers, 6);
  EXPECT_FALSE(whole.single);
  for (int f = 0; f < 6; ++f) EXPECT_EQ(whole.face_layer[f], f);
  const DistanceViews none = fit_distance_views({0, 0, 0}, {}, 256, true, 0.05f, 400.0f);
  EXPECT_EQ(none.layers, 0);
  for (int f = 0; f < 6; ++f) EXPECT_EQ(none.face_layer[f], -1);
}

// Seeded random casters (1 to 12, radius 0.5 to 6) and lights in and around them,
// grazing, far and close: no caster point is ever clipped out of its view.
TEST(DistanceMapFit, RandomPlacementsNeverClipACaster) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> pos(-50.0f, 50.0f), radius(0.5f, 6.0f), near(-8.0f, 8.0f);
  std::uniform_int_distribution<int> count(1, 12), kind(0, 2);
  int single = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<glm::vec4> spheres;
    const int n = count(rng);
    for (int i = 0; i < n; ++i) spheres.emplace_back(pos(rng), pos(rng), pos(rng), radius(rng));
    glm::vec3 light(pos(rng), pos(rng), pos(rng));
    if (kind(rng) == 0) light = glm::vec3(spheres[0]) + glm::vec3(near(rng), near(rng), near(rng));
    const DistanceViews v = fit_distance_views(light, spheres, 128, true, 0.05f, 400.0f);
    single += v.single ? 1 : 0;
    expect_casters_inside(v, light, spheres, ("trial " + std::to_string(trial)).c_str());
  }
  // Both kinds of view were exercised.
  EXPECT_GT(single, 10);
  EXPECT_LT(single, 290);
}

}  // namespace
}  // namespace frameplan::render::shadows
