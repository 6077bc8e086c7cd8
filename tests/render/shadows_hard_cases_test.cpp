// The shadow algorithms' hard cases, each its own test, each judged against the CPU
// ray-cast reference (shadows/accuracy.h) with the bound it states.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "frameplan/render/mesh.h"
#include "frameplan/render/platform.h"
#include "frameplan/render/renderer.h"
#include "frameplan/render/scene_script.h"
#include "frameplan/render/shadows/accuracy.h"
#include "frameplan/render/shadows/factory.h"
#include "shadow_family.h"
#include "shadow_scenes.h"

namespace frameplan::render {
namespace {

using testing::shadow_scene;

constexpr double kVolumeBound = 0.005;  // depth_fail and its relatives, per light

ShadowAccuracy measure(const scene::SceneSpec& spec, const char* variant,
                       const ShadowSettings& settings = {}) {
  AccuracyOptions options;
  options.timed_frames = 0;
  options.settings = settings;
  const ShadowAccuracy a = measure_shadow_accuracy(spec, variant, options);
  for (std::size_t l = 0; l < a.lights.size() && l < 4; ++l) {
    std::printf("  %s light %zu: %.4f%% mismatched (%lld false lit, %lld false shadowed), %lld shadowed\n",
                variant, l, 100.0 * a.lights[l].mismatch_share(),
                static_cast<long long>(a.lights[l].false_lit),
                static_cast<long long>(a.lights[l].false_shadowed),
                static_cast<long long>(a.lights[l].reference_shadowed));
  }
  return a;
}

void expect_volumes_exact(const scene::SceneSpec& spec, double bound = kVolumeBound) {
  for (const char* v : {"depth_fail", "octree_sse", "chan_durand"}) {
    const ShadowAccuracy a = measure(spec, v);
    EXPECT_LE(a.max_light_share, bound) << v;
  }
}

// thakur's angular table is a lookup from the light: where the eye is does not matter,
// but its spans place shadow edges to within half a table cell (angular_table.h), so its
// bound is its own, pinned per case at about 1.5x what it measured.
void expect_table_within(const scene::SceneSpec& spec, double bound, const ShadowSettings& settings = {}) {
  const ShadowAccuracy a = measure(spec, "thakur", settings);
  std::printf("thakur: worst light %.4f%% mismatched (bound %.2f%%)\n", 100 * a.max_light_share, 100 * bound);
  EXPECT_LE(a.max_light_share, bound) << "thakur";
}

// The eye sits under the caster, inside light 0's shadow volume: z-pass counting would
// invert the whole screen; depth-fail does not care where the eye is.
TEST(ShadowHardCases, EyeInsideShadowVolume) {
  scene::SceneSpec spec = shadow_scene("car", 1, 0);
  spec.light_positions = {{0, -30, 0}};
  spec.camera = scene::CameraSpec{{0, -47, 0}, {12, -50, 9}, 70};
  const ShadowAccuracy none = measure(spec, "none");
  // The eye really is in shadow: a good part of what it sees is too.
  ASSERT_GT(none.lights[0].reference_shadowed, 1500);
  expect_volumes_exact(spec);
  expect_table_within(spec, 0.005);  // measured 0.24%
}

// The near plane cuts through the side of a shadow volume (the eye on its boundary).
TEST(ShadowHardCases, NearPlaneCrossesAVolume) {
  scene::SceneSpec spec = shadow_scene("shapes", 1, 0);
  spec.objects = 1;
  spec.light_positions = {{0, -30, 0}};
  spec.camera = scene::CameraSpec{{6.2, -46, 0}, {6.2, -50, -12}, 70};
  const ShadowAccuracy none = measure(spec, "none");
  ASSERT_GT(none.lights[0].reference_shadowed, 500);
  ASSERT_LT(none.lights[0].reference_shadowed, 160 * 90 - 500);
  expect_volumes_exact(spec);
  expect_table_within(spec, 0.005);  // measured 0.15%
}

// A light inside the caster's bounding box, very close to its surface (a bounding-box
// corner pulled in 15%; the car does not fill its corners).
TEST(ShadowHardCases, LightInsideCasterBoundingBox) {
  Mesh mesh = load_mesh("car");
  fit_mesh_to_room(mesh, 100.0f);
  const Bounds b = bounds(mesh);
  const glm::vec3 corner = b.max - 0.15f * (b.max - b.min);
  scene::SceneSpec spec = shadow_scene("car", 1, 0);
  spec.objects = 1;
  spec.mesh_position = scene::Vec3{0, -40, 0};
  // Object 0 is turned by a seeded yaw: place the light through its transform.
  const SceneScript script(spec);
  const glm::vec3 light = glm::vec3(script.objects()[0].world_from_object * glm::vec4(corner, 1.0f));
  spec.light_positions = {{light.x, light.y, light.z}};
  const ShadowAccuracy none = measure(spec, "none");
  // Outside the mesh: the light reaches some pixels and not others.
  ASSERT_GT(none.lights[0].reference_shadowed, 500);
  ASSERT_LT(none.lights[0].reference_shadowed, 160 * 90 - 500);
  expect_volumes_exact(spec);
  expect_table_within(spec, 0.005);  // measured 0.15%
}

// Grazing light: the eye close to the caster, the light low at its side, so most of
// what is seen is lit at a grazing angle. Without bias the shadow map shadows the lit
// surfaces themselves (acne); the default constant plus slope-scaled bias removes it.
TEST(ShadowHardCases, GrazingLightAcneWithAndWithoutBias) {
  scene::SceneSpec spec = shadow_scene("battleship", 1, 0);
  spec.objects = 1;
  spec.camera = scene::CameraSpec{{0, -36, 10}, {0, -40, 0}, 60};
  spec.light_positions = {{-25, -38, 2}};
  ShadowSettings no_bias;
  no_bias.bias = 0.0f;
  no_bias.slope_bias = 0.0f;
  const ShadowAccuracy acne = measure(spec, "shadow_map", no_bias);
  const ShadowAccuracy biased = measure(spec, "shadow_map");
  std::printf("grazing: %.3f%% without bias, %.3f%% with the default bias\n",
              100 * acne.mismatch_share, 100 * biased.mismatch_share);
  // Measured (160x90, 512^2 map): 76 acne pixels without bias, 3 with it.
  EXPECT_GE(acne.lights[0].false_shadowed, 50);
  EXPECT_LE(biased.lights[0].false_shadowed, 10);
  EXPECT_LT(biased.mismatch_share, 0.005);
  expect_volumes_exact(spec);  // the volumes have no bias to tune
  expect_table_within(spec, 0.005);  // measured 0.35%
}

// A light grazing the floor (a unit above it, 30 away) beside cars resting on it: much of
// each car faces away from the light while its interpolated normals, near the terminator,
// still face it. Those triangles lie in their own mesh's shadow: the ray cast finds it,
// and the lit pass must not light them (it decides facing by the triangle, not only by
// the interpolated normal). The volume algorithms, whose caps are the light-facing
// triangles, do not mark those triangles, so their shadow there is the lit pass's to keep.
TEST(ShadowHardCases, GrazingLightLeavesTheTerminatorUnlit) {
  scene::SceneSpec spec = shadow_scene("car", 1, 0, 320, 180);
  spec.mesh_position = scene::Vec3{0, -50 + testing::half_height("car"), 0};
  spec.light_positions = {{30, -49, 5}};
  AccuracyOptions options;
  options.timed_frames = 0;
  options.keep_images = true;
  const ShadowAccuracy lit = measure_shadow_accuracy(spec, "none", options);
  scene::SceneSpec dark = spec;
  dark.static_lights = 0;
  dark.light_positions.clear();
  const ShadowAccuracy ambient = measure_shadow_accuracy(dark, "none", options);
  ASSERT_EQ(lit.frame.rgba.size(), ambient.frame.rgba.size());
  const std::vector<PixelClass>& classes = lit.lights[0].classes;
  std::int64_t facing_away = 0, brightened = 0;
  for (std::size_t i = 0; i < classes.size(); ++i) {
    if (classes[i] != PixelClass::kFacingAway) continue;
    ++facing_away;
    for (int c = 0; c < 3; ++c) {
      // One 8-bit step of slack: the two frames round alike but not bit for bit.
      if (std::abs(lit.frame.rgba[i * 4 + c] - ambient.frame.rgba[i * 4 + c]) > 1) {
        ++brightened;
        break;
      }
    }
  }
  std::printf("grazing: %lld pixels face away from the light, %lld of them brightened by it\n",
              static_cast<long long>(facing_away), static_cast<long long>(brightened));
  ASSERT_GT(facing_away, 300);  // the case really has a terminator to get right
  EXPECT_EQ(brightened, 0);
  for (const char* v : {"depth_fail", "octree_sse", "chan_durand"}) {
    options.keep_images = false;
    const ShadowAccuracy a = measure_shadow_accuracy(spec, v, options);
    const ShadowConfusion& s = a.lights[0].shadow;
    std::printf("  %s: %lld reference pixels, IoU %.4f, recall %.4f\n", v,
                static_cast<long long>(s.reference_shadowed()), s.iou(), s.recall());
    ASSERT_GT(s.reference_shadowed(), 200) << v;
    EXPECT_GE(s.iou(), 0.95) << v;  // the exact algorithms' bound: only edge pixels differ
  }
}

// The open 599-face tiger: every boundary edge is a silhouette edge (two-sided volumes).
TEST(ShadowHardCases, OpenMeshBoundaryEdgesAreSilhouettes) {
  const scene::SceneSpec spec = shadow_scene("tiger", 1, 1);
  expect_volumes_exact(spec);
  const Mesh mesh = load_mesh("tiger");
  std::unique_ptr<Platform> p = create_platform(PlatformKind::kOsmesa);
  {
    auto technique = make_shadow_technique("depth_fail");
    Renderer r(*p, spec, mesh);
    ASSERT_FALSE(r.adjacency().closed());
    ASSERT_GT(r.adjacency().boundary_edges, 0);
    r.set_shadow_technique(technique.get());
    const FrameStats stats = r.render_frame(2);
    // Per light and object at least every boundary edge.
    EXPECT_GE(stats.counters.silhouette_edges, 2 * spec.objects * r.adjacency().boundary_edges);
    p->make_current();
  }
  expect_table_within(spec, 0.005);  // two-sided spans; measured 0.15%
}

// The room's walls meet coplanar-edged at the corners: the eye looks into a corner where
// two casters' shadows fall across both walls and the floor.
TEST(ShadowHardCases, CoplanarRoomWallsInACorner) {
  scene::SceneSpec spec = shadow_scene("car", 1, 0);
  spec.mesh_position = scene::Vec3{40, -40, 40};
  spec.light_positions = {{44, -28, 15}};
  spec.camera = scene::CameraSpec{{15, -30, 25}, {50, -45, 50}, 75};
  const ShadowAccuracy none = measure(spec, "none");
  ASSERT_GT(none.lights[0].reference_shadowed, 100);
  expect_volumes_exact(spec);
  EXPECT_LE(measure(spec, "shadow_map").max_light_share, 0.01);
  expect_table_within(spec, 0.005);  // measured 0.10%
}

// No lights: every technique draws nothing and the image is the ambient pass.
TEST(ShadowHardCases, ZeroLights) {
  const scene::SceneSpec spec = shadow_scene("car", 0, 0);
  const Mesh mesh = load_mesh(spec.mesh);
  std::unique_ptr<Platform> p = create_platform(PlatformKind::kOsmesa);
  RendererOptions options;
  options.check_errors = true;
  Image plain;
  {
    Renderer r(*p, spec, mesh, options);
    r.render_frame(2);
    plain = r.read_image();
  }
  for (std::string_view v : implemented_shadow_variants()) {
    auto technique = make_shadow_technique(v);
    Renderer r(*p, spec, mesh, options);
    r.set_shadow_technique(technique.get());
    const FrameStats stats = r.render_frame(2);
    EXPECT_EQ(stats.counters.shadow_draw_calls, 0) << v;
    EXPECT_EQ(stats.counters.shadow_volume_triangles, 0) << v;
    EXPECT_EQ(r.read_image().rgba, plain.rgba) << v;
    p->make_current();
  }
}

// 64 lights (16 static, 48 dynamic): no GL errors, and every light's shadows right.
TEST(ShadowHardCases, SixtyFourLights) {
  scene::SceneSpec spec = shadow_scene("car", 16, 48, 96, 54);
  ShadowSettings small_maps;
  small_maps.shadow_map_size = 64;
  for (const char* v : {"depth_fail", "octree_sse"}) {
    const ShadowAccuracy a = measure(spec, v, small_maps);
    ASSERT_EQ(a.lights.size(), 64u);
    EXPECT_LE(a.max_light_share, 0.01) << v;  // 96x54: one pixel is 0.02%
  }
  const ShadowAccuracy sm = measure(spec, "shadow_map", small_maps);
  ASSERT_EQ(sm.lights.size(), 64u);
  EXPECT_LE(sm.mismatch_share, 0.02);  // 64^2 maps: blocky shadow edges
  // 96x54 (one pixel 0.02%) with 64 lights, some near the casters: measured 1.10% worst.
  expect_table_within(spec, 0.015);
}

// A mesh with a zero-area triangle (distinct, collinear corners) and one with a
// repeated index: neither casts, neither breaks the volumes.
TEST(ShadowHardCases, DegenerateTriangleInTheMesh) {
  const std::string path = ::testing::TempDir() + "/frameplan_degenerate_cube.obj";
  {
    std::ofstream obj(path);
    obj << "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
           "v 0 -1 -1\n"
           "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 4 8 7\nf 4 7 3\n"
           "f 1 5 8\nf 1 8 4\nf 2 3 7\nf 2 7 6\n"
           "f 1 9 2\nf 3 3 4\n";
  }
  scene::SceneSpec spec = shadow_scene(path, 1, 1);
  expect_volumes_exact(spec);
  EXPECT_LE(measure(spec, "shadow_map").max_light_share, 0.005);
  // The cube's faces are large: a span stores its far corner's distance, so the floor in
  // contact with the cube is lit (angular_table.h); measured 1.57% worst (false lit).
  expect_table_within(spec, 0.025);
}

}  // namespace
}  // namespace frameplan::render
