// The scene layout (scene/layout.h): light paths independent of the light count, and the
// shadow volumes' fill, the cube maps' reach and the objects' view coverage against
// geometry worked out by hand.
#include "frameplan/scene/layout.h"

#include <cmath>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "frameplan/scene/features.h"

namespace frameplan::scene {
namespace {

constexpr double kPi = 3.14159265358979323846;

// One caster of radius 4 (the default room's) at `caster`, one static light at `light`,
// a fixed camera at the origin looking down +z with a 60-degree field of view.
SceneSpec one_caster(Vec3 caster, Vec3 light) {
  SceneSpec s;
  s.width = 320;
  s.height = 180;
  s.objects = 1;
  s.static_lights = 1;
  s.dynamic_lights = 0;
  s.mesh_position = caster;
  s.light_positions = {light};
  s.camera = CameraSpec{{0, 0, 0}, {0, 0, 1}, 60};
  return s;
}

// The screen share of a sphere of radius r centred on the view axis at distance d: its
// image is a disc of radius tan(asin(r / d)) on the image plane at distance 1.
double disc_share(double r, double d, double aspect) {
  const double t = std::tan(std::asin(r / d));
  const double tan_half = std::tan(30.0 * kPi / 180.0);
  return kPi * t * t / (4 * tan_half * tan_half * aspect);
}

TEST(SceneLayout, LightPathsDoNotDependOnHowManyLightsFollow) {
  SceneSpec few;
  few.objects = 25;
  few.static_lights = 1;
  few.dynamic_lights = 2;
  SceneSpec many = few;
  many.dynamic_lights = 7;
  const SceneLayout a(few), b(many);
  ASSERT_EQ(a.light_paths().size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::int64_t frame : {0, 17, 239}) {
      EXPECT_EQ(a.light_position(i, frame), b.light_position(i, frame)) << i << " " << frame;
    }
  }
  const std::vector<VolumeCoverage> fa = volume_coverage_per_light(few),
                                    fb = volume_coverage_per_light(many);
  ASSERT_EQ(fa.size(), 3u);
  ASSERT_EQ(fb.size(), 8u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(fa[i].fill, fb[i].fill);
    EXPECT_DOUBLE_EQ(fa[i].span_px, fb[i].span_px);
  }
}

// The mesh's projected share (scene/mesh_properties.h) is taken from the elevation the
// scripted camera sees the objects from: the camera swings in yaw only, so at every frame.
TEST(SceneLayout, CameraSeesTheObjectsFromTheMeshTablesElevation) {
  for (double distance : {12.0, 20.0}) {
    SceneSpec s;
    s.objects = 25;
    s.caster_distance = distance;
    const SceneLayout l(s);
    for (std::int64_t frame : {0, 30, 90}) {
      const CameraPose c = l.camera(frame);
      const glm::vec3 towards = glm::normalize(c.position - c.target);
      EXPECT_NEAR(towards.y, camera_elevation_sine(), 1e-5) << distance << " " << frame;
    }
  }
}

TEST(SceneLayout, DynamicLightsMoveAndStaticOnesStay) {
  SceneSpec s;
  s.static_lights = 1;
  s.dynamic_lights = 1;
  const SceneLayout l(s);
  EXPECT_EQ(l.light_position(0, 0), l.light_position(0, 60));
  EXPECT_GT(glm::distance(l.light_position(1, 0), l.light_position(1, 60)), 1.0);
}

TEST(VolumeFill, LightBehindTheCameraDoublesTheCastersDisc) {
  // The volume runs away from the camera inside the caster's image: every ray that meets
  // the sphere crosses its lit cap and then its dark cap or a side, and no other ray
  // meets the volume. Expected: 2 x the disc's share. Tolerance 5%: the 32 x 18 ray grid
  // against a disc 18 rays across (it is 4.1% low).
  const SceneSpec s = one_caster({0, 0, 8}, {0, 0, -10});
  const std::vector<VolumeCoverage> c = volume_coverage_per_light(s);
  ASSERT_EQ(c.size(), 1u);
  const double expected = 2 * disc_share(4, 8, 320.0 / 180.0);
  EXPECT_NEAR(c[0].fill, expected, 0.05 * expected);
  // The extrusion runs down the view axis: it stays at the screen's centre.
  EXPECT_NEAR(c[0].span_px, 0.0, 1e-6);
}

TEST(VolumeFill, AVolumeBehindTheCameraCostsNothing) {
  // The caster behind the camera, its volume running further away (-z). The light's cube
  // map still gets the caster (the camera does not matter to it).
  const SceneSpec s = one_caster({0, 0, -40}, {0, 0, -20});
  const VolumeCoverage c = volume_coverage_per_light(s).at(0);
  EXPECT_EQ(c.fill, 0.0);
  EXPECT_EQ(c.span_px, 0.0);
  EXPECT_EQ(c.cube_faces, 1.0);
}

TEST(VolumeFill, ALightInsideItsCasterCastsNoVolume) {
  // No volume, and every face of the cube map is the caster's, all of it.
  const SceneSpec s = one_caster({0, 0, 20}, {0, 1, 20});
  const VolumeCoverage c = volume_coverage_per_light(s).at(0);
  EXPECT_EQ(c.fill, 0.0);
  EXPECT_EQ(c.span_px, 0.0);
  EXPECT_EQ(c.cube_faces, 6.0);
  EXPECT_EQ(c.cube_texels, 6.0 * kCubeMapSize * kCubeMapSize);
}

// The texels of a sphere (radius 4, the default room's casters) `distance` from the
// light, whose direction is at face coordinates with u^2 + v^2 = q: its solid angle times
// (size / 2)^2 (1 + q)^(3/2) per steradian.
double disc_texels(double distance, double q) {
  const double solid = 2 * kPi * (1 - std::sqrt(1 - 16 / (distance * distance)));
  return solid * 0.25 * kCubeMapSize * kCubeMapSize * std::pow(1 + q, 1.5);
}

TEST(CubeCoverage, ACasterOnAnAxisIsInOneFaceAtItsCentre) {
  const VolumeCoverage c = volume_coverage_per_light(one_caster({0, 0, 40}, {0, 0, 20})).at(0);
  EXPECT_EQ(c.cube_faces, 1.0);
  EXPECT_NEAR(c.cube_texels, disc_texels(20, 0), 1e-6 * disc_texels(20, 0));
  // About 8 300 texels: a sphere of radius 4 at 20 covers 0.127 sr, at 256^2 per steradian.
  EXPECT_NEAR(c.cube_texels, 8.3e3, 0.1e3);
}

TEST(CubeCoverage, OffTheFacesCentreATexelSpansLess) {
  // At (20, 10, 0) from the light: face +x at u = 0.5, 1.25^1.5 = 1.40 times the centre's
  // texels per steradian, and outside face +y's frustum (10 - 20 = -10, beyond the sphere's
  // reach of -4 sqrt 2): one face.
  const VolumeCoverage c = volume_coverage_per_light(one_caster({20, 10, 30}, {0, 0, 30})).at(0);
  EXPECT_EQ(c.cube_faces, 1.0);
  const double d = std::sqrt(500.0);
  EXPECT_NEAR(c.cube_texels, disc_texels(d, 0.25), 1e-5 * disc_texels(d, 0.25));
}

TEST(CubeCoverage, ACasterOnAnEdgeOrACornerIsInEveryFaceItTouches) {
  // On the diagonal between faces +x and +y, then on the corner of +x, +y and +z.
  EXPECT_EQ(volume_coverage_per_light(one_caster({15, 15, 0}, {0, 0, 0})).at(0).cube_faces,
            2.0);
  EXPECT_EQ(volume_coverage_per_light(one_caster({15, 15, 15}, {0, 0, 0})).at(0).cube_faces,
            3.0);
  // Just past face +y's frustum (10 - 20 = -10, beyond -4 sqrt 2 = -5.66) and just inside
  // it (16 - 20 = -4).
  EXPECT_EQ(volume_coverage_per_light(one_caster({20, 10, 0}, {0, 0, 0})).at(0).cube_faces,
            1.0);
  EXPECT_EQ(volume_coverage_per_light(one_caster({20, 16, 0}, {0, 0, 0})).at(0).cube_faces,
            2.0);
}

TEST(CubeCoverage, AFarCastersDiscCoversAFractionOfATexel) {
  // Far: the disc a fifth of a texel (casters stay in the room, lights placed by the spec
  // need not). 200 000 casters: VolumeFill.ManyCastersAreSampledAndScaled.
  const VolumeCoverage far =
      volume_coverage_per_light(one_caster({0, 0, 0}, {0, 0, -4000})).at(0);
  EXPECT_EQ(far.cube_faces, 1.0);
  EXPECT_GT(far.cube_texels, 0.0);
  EXPECT_LT(far.cube_texels, 1.0);
}

TEST(VolumeFill, HardPlacementsStayFiniteAndBounded) {
  // The camera inside the volume, the light at the camera, the light on the caster's
  // surface, the light grazing the view axis: every ray meets at most two side crossings
  // and two caps per caster.
  for (const auto& [caster, light] : std::vector<std::pair<Vec3, Vec3>>{
           {{0, 0, 20}, {0, 0, 40}},
           {{0, 0, 20}, {0, 0, 0}},
           {{0, 0, 20}, {0, 0, 16}},
           {{0, 0, 20}, {0, 4, 20}},
           {{4, 0, 20}, {0, 0, 0}}}) {
    const VolumeCoverage c = volume_coverage_per_light(one_caster(caster, light)).at(0);
    EXPECT_TRUE(std::isfinite(c.fill));
    EXPECT_GE(c.fill, 0.0);
    EXPECT_LE(c.fill, 4.0);
    // No longer than the screen's diagonal.
    EXPECT_TRUE(std::isfinite(c.span_px));
    EXPECT_GE(c.span_px, 0.0);
    EXPECT_LE(c.span_px, std::hypot(320.0, 180.0) + 1e-6);
  }
}

TEST(VolumeFill, ACloserLightCastsAWiderVolume) {
  // Seen from the side, the volume of a light near the caster spreads wider than that of
  // a far one.
  SceneSpec s = one_caster({0, 0, 30}, {-10, 0, 30});
  SceneSpec far = one_caster({0, 0, 30}, {-40, 0, 30});
  EXPECT_GT(volume_coverage_per_light(s).at(0).fill,
            1.2 * volume_coverage_per_light(far).at(0).fill);
}

TEST(VolumeFill, ASideLightsExtrusionCrossesToTheScreensEdge) {
  // Caster on the view axis at z = 20, light straight to its left: the extrusion runs
  // along +x at the caster's depth, from the screen's centre to its right edge, half the
  // screen's width: 160 pixels.
  const SceneSpec s = one_caster({0, 0, 20}, {-20, 0, 20});
  EXPECT_NEAR(volume_coverage_per_light(s).at(0).span_px, 160.0, 1e-3);
  // Light behind and to the left: the extrusion runs away to a vanishing point 45 degrees
  // right of the axis, just inside the screen's half-width of atan(aspect tan 30) = 45.7
  // degrees: x_ndc = tan 45 / (aspect tan 30) = 0.974, so 0.974 x 160 = 155.9 pixels.
  const SceneSpec behind = one_caster({0, 0, 20}, {-20, 0, 0});
  EXPECT_NEAR(volume_coverage_per_light(behind).at(0).span_px,
              160.0 / ((320.0 / 180.0) * std::tan(30.0 * kPi / 180.0)), 1e-3);  // float layout
}

TEST(VolumeFill, SeededLightsPastTheCastOnesTakeTheirMean) {
  SceneSpec s;
  s.objects = 4;
  s.static_lights = 0;
  s.dynamic_lights = kVolumeFillExactLights + 8;
  const std::vector<VolumeCoverage> c = volume_coverage_per_light(s);
  ASSERT_EQ(c.size(), static_cast<std::size_t>(kVolumeFillExactLights + 8));
  std::vector<double> fill;
  double mean = 0, mean_span = 0;
  for (int i = 0; i < kVolumeFillExactLights; ++i) {
    mean += c[static_cast<std::size_t>(i)].fill / kVolumeFillExactLights;
    mean_span += c[static_cast<std::size_t>(i)].span_px / kVolumeFillExactLights;
  }
  for (const VolumeCoverage& v : c) fill.push_back(v.fill);
  for (std::size_t i = kVolumeFillExactLights; i < fill.size(); ++i) {
    EXPECT_NEAR(c[i].fill, mean, 1e-12 * mean);
    EXPECT_NEAR(c[i].span_px, mean_span, 1e-12 * mean_span);
  }
  // And the seeded lights differ from each other: where a light sits matters.
  double lo = fill[0], hi = fill[0];
  for (int i = 0; i < kVolumeFillExactLights; ++i) {
    lo = std::min(lo, fill[static_cast<std::size_t>(i)]);
    hi = std::max(hi, fill[static_cast<std::size_t>(i)]);
  }
  EXPECT_GT(hi, 1.5 * lo);
}

TEST(VolumeFill, NoCastersOrNoLights) {
  SceneSpec s;
  s.objects = 0;
  s.static_lights = 2;
  s.dynamic_lights = 0;
  EXPECT_EQ(volume_coverage_per_light(s), std::vector<VolumeCoverage>(2));
  s.objects = 3;
  s.static_lights = 0;
  s.dynamic_lights = 0;
  EXPECT_TRUE(volume_coverage_per_light(s).empty());
}

TEST(VolumeFill, FeaturesSumTheLightsTimesThePixels) {
  SceneSpec s;
  s.objects = 9;
  s.static_lights = 1;
  s.dynamic_lights = 2;
  // Without shadows no volume is built: nothing to estimate.
  EXPECT_EQ(features(s).volume_pixels, 0.0);
  EXPECT_EQ(features(s).volume_span_px, 0.0);
  s.effects[Subsystem::kShadows] = EffectChoice{false, "depth_fail"};
  double sum = 0, span = 0;
  for (const VolumeCoverage& c : volume_coverage_per_light(s)) {
    sum += c.fill;
    span += c.span_px;
  }
  const Features f = features(s);
  EXPECT_NEAR(f.volume_pixels, sum * s.width * s.height, 1e-9 * sum * s.width * s.height);
  EXPECT_NEAR(f.volume_span_px, span, 1e-9 * span);
  double faces = 0, texels = 0;
  for (const VolumeCoverage& c : volume_coverage_per_light(s)) {
    faces += c.cube_faces;
    texels += c.cube_texels;
  }
  EXPECT_NEAR(f.cube_faces, faces, 1e-9 * faces);
  EXPECT_NEAR(f.cube_texels, texels, 1e-9 * texels);
  // Nine casters, three lights: each caster in at least one face of each light's map.
  EXPECT_GE(faces, 27.0);
  EXPECT_GT(sum, 0.0);
  EXPECT_GT(span, 0.0);
}

TEST(VolumeFill, ManyCastersAreSampledAndScaled) {
  // Past kVolumeFillCastObjects casters an even sample stands for all of them, so a plan's
  // search up to a million objects stays quick. Against casting every one: within 10% at
  // 400 and 1000 casters, lights seeded.
  for (int n : {400, 1000}) {
    SceneSpec s;
    s.objects = n;
    s.static_lights = 2;
    s.dynamic_lights = 0;
    const SceneLayout layout(s);
    for (std::size_t light : {0u, 1u}) {
      const double sampled = volume_coverage(layout, light, s.width, s.height).fill;
      const double all =
          volume_coverage(layout, light, s.width, s.height, static_cast<std::size_t>(n)).fill;
      EXPECT_NEAR(sampled, all, 0.10 * all) << n << " casters, light " << light;
      EXPECT_GT(all, 0.0);
    }
  }
  SceneSpec s;
  s.objects = 200000;
  s.static_lights = 1;
  s.dynamic_lights = 0;
  const VolumeCoverage many = volume_coverage_per_light(s).at(0);
  EXPECT_TRUE(std::isfinite(many.fill));
  EXPECT_TRUE(std::isfinite(many.span_px));
  EXPECT_GT(many.fill, 0.0);
  // Each caster in one to six faces of the cube map, its texels finite.
  EXPECT_GE(many.cube_faces, 200000.0);
  EXPECT_LE(many.cube_faces, 6.0 * 200000);
  EXPECT_TRUE(std::isfinite(many.cube_texels));
  EXPECT_GT(many.cube_texels, 0.0);
}

// The objects on the camera's screen (view_coverage): the fixed camera of one_caster, the
// caster's image against the ellipse its tangent cone cuts from the image plane. The rays
// are a 160 x 90 grid, so an image of a few hundred rays is right to a few percent.
TEST(ViewCoverage, ACasterOnTheAxisCoversItsDisc) {
  const SceneSpec s = one_caster({0, 0, 20}, {0, 10, 0});
  const ViewCoverage v = view_coverage(SceneLayout(s));
  EXPECT_EQ(v.in_view, 1.0);  // wholly inside the view's side planes
  const double disc = disc_share(4, 20, 320.0 / 180.0);
  EXPECT_NEAR(v.sphere_screens, disc, 0.03 * disc);
}

TEST(ViewCoverage, OffTheAxisTheImageStretches) {
  // Centre 25 degrees off the axis, 20 away: the ellipse's semi-axes are
  // (tan(25 + a) - tan(25 - a)) / 2 and sin a / sqrt(cos^2 25 - sin^2 a), sin a = 4 / 20.
  const double theta = 25.0 * kPi / 180.0, a = std::asin(0.2);
  const SceneSpec s = one_caster({20 * std::sin(theta), 0, 20 * std::cos(theta)}, {0, 10, 0});
  const ViewCoverage v = view_coverage(SceneLayout(s));
  EXPECT_EQ(v.in_view, 1.0);
  const double along = 0.5 * (std::tan(theta + a) - std::tan(theta - a));
  const double across = std::sin(a) / std::sqrt(std::cos(theta) * std::cos(theta) - 0.04);
  const double tan_half = std::tan(30.0 * kPi / 180.0);
  const double screen = 4 * tan_half * tan_half * 320.0 / 180.0;  // the image plane's area
  const double expected = kPi * along * across / screen;
  EXPECT_NEAR(v.sphere_screens, expected, 0.03 * expected);
  EXPECT_GT(v.sphere_screens, disc_share(4, 20, 320.0 / 180.0) * 1.2);  // not the disc
}

TEST(ViewCoverage, ACasterOnTheViewsEdgeIsHalfInView) {
  // Centred on the right side plane: half its surface, and so half its triangles, on each
  // side (though the inner half's image is the smaller: it is nearer the axis).
  const double half_w = std::tan(30.0 * kPi / 180.0) * 320.0 / 180.0;
  const double z = 20 / std::sqrt(1 + half_w * half_w);
  const ViewCoverage edge = view_coverage(SceneLayout(one_caster({z * half_w, 0, z}, {0, 10, 0})));
  EXPECT_NEAR(edge.in_view, 0.5, 1e-6);  // the layout keeps positions in floats
  // A quarter of its radius further out: the cap inside is 3/4 r high, 3/8 of the surface.
  const glm::dvec3 centre(z * half_w, 0, z);
  const glm::dvec3 normal = glm::normalize(glm::dvec3(1, 0, -half_w));  // the plane's, outwards
  const glm::dvec3 beyond = centre + 1.0 * normal;  // r = 4
  const ViewCoverage past =
      view_coverage(SceneLayout(one_caster({beyond.x, beyond.y, beyond.z}, {0, 10, 0})));
  EXPECT_NEAR(past.in_view, 0.375, 1e-6);
}

TEST(ViewCoverage, BehindTheCameraOrBesideTheViewNothingIsSeen) {
  for (Vec3 caster : {Vec3{0, 0, -20}, Vec3{40, 0, 5}, Vec3{0, -30, 3}}) {
    const ViewCoverage v = view_coverage(SceneLayout(one_caster(caster, {0, 10, 0})));
    EXPECT_EQ(v.in_view, 0.0) << caster[0] << ", " << caster[1] << ", " << caster[2];
    EXPECT_EQ(v.sphere_screens, 0.0);
  }
}

TEST(ViewCoverage, AnEyeInsideItsCasterSeesItEverywhere) {
  // Every pixel is the sphere's; only the part of its surface inside the view's frustum
  // is in view.
  const ViewCoverage v = view_coverage(SceneLayout(one_caster({0, 0, 1}, {0, 10, 0})));
  EXPECT_GT(v.in_view, 0.0);
  EXPECT_LT(v.in_view, 0.5);
  EXPECT_DOUBLE_EQ(v.sphere_screens, 1.0);
}

TEST(ViewCoverage, TheScriptedGridAndItsSampling) {
  // The default room and camera: one object wholly in view at every swing frame; a grid
  // of 125 with some in view, the rest beside it.
  SceneSpec s;
  s.objects = 1;
  EXPECT_EQ(view_coverage_of(s).in_view, 1.0);
  s.objects = 125;
  const ViewCoverage grid = view_coverage_of(s);
  EXPECT_GT(grid.in_view, 10.0);
  EXPECT_LT(grid.in_view, 60.0);
  EXPECT_GT(grid.sphere_screens, 1.0);  // the spheres overlap: their pixels count again
  // Neither the lights nor the mesh move an object or the camera.
  SceneSpec other = s;
  other.mesh = "battleship";
  other.static_lights = 7;
  EXPECT_EQ(view_coverage_of(other), grid);
  EXPECT_EQ(view_coverage(SceneLayout(s)), grid);
  // 200 000 objects: sampled, finite, at most all of them in view.
  s.objects = 200000;
  const ViewCoverage many = view_coverage_of(s);
  EXPECT_TRUE(std::isfinite(many.in_view));
  EXPECT_GT(many.in_view, 0.0);
  EXPECT_LE(many.in_view, 200000.0);
  EXPECT_TRUE(std::isfinite(many.sphere_screens));
  s.objects = 0;
  EXPECT_EQ(view_coverage_of(s).in_view, 0.0);
}

}  // namespace
}  // namespace frameplan::scene
