// Per-mesh features (scene/mesh_properties.h, work_features.h): the expectations on meshes
// whose answer is known by hand, OBJ input errors, how a measured row finds its mesh, and
// a synthetic law in the shadow-volume triangles recovered held out by whole meshes.
// (tests/render/mesh_properties_test.cpp pins the built-in table to the real meshes.)
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "frameplan/model/composition.h"
#include "frameplan/model/models_file.h"
#include "frameplan/model/work_features.h"
#include "frameplan/scene/features.h"
#include "frameplan/scene/mesh_properties.h"
#include "frameplan/scene/scene_json.h"
#include "synthetic_rows.h"

namespace frameplan::model {
namespace {

using test_rows::synthetic_row;

std::string write_obj(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/frameplan_mesh_features_" + name;
  std::ofstream(path) << text;
  return path;
}

// A unit cube of six quads: 12 triangles, 18 edges (12 cube edges, 6 face diagonals).
// Every cube edge joins faces at 90 degrees: a silhouette edge for half of all light
// directions; a diagonal joins coplanar faces: never. So 6 silhouette edges, volume
// triangles 12 (the lit half of the faces, twice) + 2 x 6, and 6 faces facing a viewer.
TEST(MeshFeatures, CubeExpectationsAreExact) {
  const std::string obj = write_obj("cube.obj",
                                    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                    "v 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                                    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\n"
                                    "f 3 4 8 7\nf 4 1 5 8\n");
  const scene::MeshProperties p = scene::obj_mesh_properties(obj);
  EXPECT_EQ(p.faces, 12);
  EXPECT_EQ(p.vertices, 8);
  EXPECT_EQ(p.edges, 18);
  EXPECT_EQ(p.boundary_edges, 0);
  EXPECT_TRUE(p.closed);
  EXPECT_NEAR(p.silhouette_edges, 6.0, 1e-12);
  EXPECT_NEAR(p.volume_triangles, 24.0, 1e-12);
  EXPECT_NEAR(p.raster_triangles, 6.0, 1e-12);
  // The silhouette's length: half of the twelve unit edges, in bounding radii (sqrt(3) / 2).
  EXPECT_NEAR(p.side_length, 6.0 / (std::sqrt(3.0) / 2), 1e-12);
  // Seen along d, a unit cube covers |dx| + |dy| + |dz|: at elevation e over all yaws, on
  // average sin e + cos e 4 / pi, of a bounding disc of radius sqrt(3) / 2. The estimate
  // rasterizes 24 yaws: within 0.5% of the exact mean.
  const double se = scene::camera_elevation_sine(), ce = std::sqrt(1 - se * se);
  const double cube_share = (se + ce * 4 / std::acos(-1.0)) / (std::acos(-1.0) * 3 / 4);
  EXPECT_NEAR(p.projected_share, cube_share, 0.005 * cube_share);
}

// The projected share does not depend on the mesh's size or where it sits: the renderer
// fits every mesh to the same bounding radius about its box's centre.
TEST(MeshFeatures, ProjectedShareIgnoresScaleAndPlace) {
  const scene::MeshProperties unit = scene::obj_mesh_properties(write_obj(
      "unit.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                  "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n"));
  const scene::MeshProperties moved = scene::obj_mesh_properties(write_obj(
      "moved.obj", "v 10 -5 3\nv 40 -5 3\nv 40 25 3\nv 10 25 3\nv 10 -5 33\nv 40 -5 33\n"
                   "v 40 25 33\nv 10 25 33\n"
                   "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n"));
  EXPECT_NEAR(moved.projected_share, unit.projected_share, 1e-9);
  // A mesh of no extent covers nothing (and is not a division by zero).
  const scene::MeshProperties point =
      scene::obj_mesh_properties(write_obj("point.obj", "v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n"));
  EXPECT_EQ(point.projected_share, 0.0);
  // The widest a float allows still has a finite share (past it: BadObjNamesFileAndLine).
  const scene::MeshProperties wide = scene::obj_mesh_properties(
      write_obj("wide.obj", "v -3e38 0 0\nv 3e38 0 0\nv 0 3e38 0\nf 1 2 3\n"));
  EXPECT_GT(wide.projected_share, 0.0);
  EXPECT_TRUE(std::isfinite(wide.silhouette_edges));
  // A mesh the spec names only by its face count: the built-ins' mean.
  double mean = 0;
  for (const scene::BuiltinMeshProperties& b : scene::builtin_mesh_properties()) {
    mean += b.properties.projected_share / 4;
  }
  EXPECT_NEAR(scene::estimated_mesh_properties(5000).projected_share, mean, 1e-12);
}

// An OBJ file's properties are memoised (a plan asks for them over and over), but a file
// written again is read again.
TEST(MeshFeatures, ObjFileWrittenAgainIsReadAgain) {
  const std::string path = write_obj("rewritten.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n");
  EXPECT_EQ(scene::obj_mesh_properties(path).faces, 1);
  EXPECT_EQ(scene::obj_mesh_properties(path).faces, 1);
  write_obj("rewritten.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  EXPECT_EQ(scene::obj_mesh_properties(path).faces, 2);
  std::filesystem::remove(path);
  EXPECT_THROW(scene::obj_mesh_properties(path), scene::SpecError);
}

// One open quad: the four boundary edges are silhouette edges for every light (two-sided
// volumes), the coplanar diagonal never; every face is capped twice: 2 x 2 + 2 x 4.
TEST(MeshFeatures, OpenQuadsBoundaryAlwaysExtrudes) {
  const scene::MeshProperties p =
      scene::obj_mesh_properties(write_obj("quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"));
  EXPECT_EQ(p.edges, 5);
  EXPECT_EQ(p.boundary_edges, 4);
  EXPECT_FALSE(p.closed);
  EXPECT_NEAR(p.silhouette_edges, 4.0, 1e-12);
  EXPECT_NEAR(p.volume_triangles, 12.0, 1e-12);
  EXPECT_NEAR(p.raster_triangles, 2.0, 1e-12);
  // The four unit boundary edges, once each, in bounding radii (sqrt(2) / 2).
  EXPECT_NEAR(p.side_length, 4.0 / (std::sqrt(2.0) / 2), 1e-12);
  // Either side of a flat quad counts: cos e |sin yaw|, 2 cos e / pi on average, of a disc
  // of radius sqrt(2) / 2.
  const double se = scene::camera_elevation_sine(), ce = std::sqrt(1 - se * se);
  const double quad_share = 4 * ce / (std::acos(-1.0) * std::acos(-1.0));
  EXPECT_NEAR(p.projected_share, quad_share, 0.005 * quad_share);
  // The second triangle wound the other way: the diagonal is misoriented, its faces face
  // opposite ways and always disagree, which two-sided volumes count as no silhouette.
  const scene::MeshProperties flipped = scene::obj_mesh_properties(
      write_obj("flipped.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 4 3\n"));
  EXPECT_FALSE(flipped.closed);
  EXPECT_NEAR(flipped.silhouette_edges, 4.0, 1e-12);
  EXPECT_NEAR(flipped.side_length, 4.0 / (std::sqrt(2.0) / 2), 1e-12);
}

// A two-sided interior edge extrudes twice: two unit quads folded at 90 degrees along a
// shared edge, wound the same way round it (consistently). Seen from a light, the fold is
// a silhouette edge when the faces disagree (1/2 of the directions: 90 / 180), and
// two-sided volumes extrude it in both faces' volumes. The bounding box is 1 x 1 x 1.
TEST(MeshFeatures, FoldedQuadsSideLengthCountsTheFoldTwice) {
  const scene::MeshProperties p = scene::obj_mesh_properties(
      write_obj("fold.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 1 1\nv 1 1 1\n"
                            "f 1 2 3 4\nf 4 3 6 5\n"));
  EXPECT_FALSE(p.closed);
  EXPECT_EQ(p.boundary_edges, 6);
  // Six boundary edges of length 1 always; the fold (length 1) half the time, twice.
  const double radius = std::sqrt(3.0) / 2;
  EXPECT_NEAR(p.silhouette_edges, 6.5, 1e-12);
  EXPECT_NEAR(p.side_length, (6.0 + 2 * 0.5) / radius, 1e-12);
  EXPECT_NEAR(p.volume_triangles, 2 * 6 + 4 * 0.5 + 2 * 4, 1e-12);
}

// The SpecError obj_mesh_properties throws for `path`, or "" when it reads the file.
std::string obj_error(const std::string& path) {
  try {
    scene::obj_mesh_properties(path);
  } catch (const scene::SpecError& e) {
    return e.what();
  }
  return "";
}

TEST(MeshFeatures, BadObjNamesFileAndLine) {
  const std::string obj = write_obj("bad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 7\n");
  const std::string what = obj_error(obj);
  ASSERT_FALSE(what.empty()) << "expected SpecError";
  EXPECT_NE(what.find(obj), std::string::npos) << what;
  EXPECT_NE(what.find("line 4"), std::string::npos) << what;
  // Coordinates past a float's range are refused, as the renderer refuses them (a mesh
  // 2e308 wide made every feature NaN, and predict print 0 ms with a NaN interval).
  const std::string huge = write_obj("huge.obj", "v -1e308 0 0\nv 1e308 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string past = obj_error(huge);
  ASSERT_FALSE(past.empty()) << "accepted a coordinate past a float's range";
  EXPECT_NE(past.find(huge), std::string::npos) << past;
  EXPECT_NE(past.find("line 1"), std::string::npos) << past;
  EXPECT_NE(past.find("float"), std::string::npos) << past;
  EXPECT_THROW(scene::obj_mesh_properties(write_obj("empty.obj", "v 0 0 0\n")), scene::SpecError);
}

// A spec's features carry its mesh's properties; every per-mesh feature scales with the
// objects.
// llvmpipe's vertex splitter (scene/mesh_properties.h shaded_vertex_count), by hand: an
// index is shaded again once another index has taken its slot (index mod 256), and every
// run of 1023 indices starts with an empty cache.
TEST(MeshFeatures, ShadedVerticesFollowTheSplittersCache) {
  using Tris = std::vector<std::array<std::int64_t, 3>>;
  EXPECT_EQ(scene::shaded_vertex_count({}), 0);
  EXPECT_EQ(scene::shaded_vertex_count(Tris{{0, 1, 2}}), 3);
  EXPECT_EQ(scene::shaded_vertex_count(Tris{{0, 1, 2}, {2, 1, 3}}), 4);  // an edge shared
  // 0 and 256 share a slot: each evicts the other.
  EXPECT_EQ(scene::shaded_vertex_count(Tris{{0, 1, 256}, {0, 1, 256}}), 5);
  // 342 copies of one triangle: 341 in the first run (3 shaded), 1 in the second (3 more).
  EXPECT_EQ(scene::shaded_vertex_count(Tris(342, {0, 1, 2})), 6);
  EXPECT_EQ(scene::shaded_vertex_count(Tris(341, {0, 1, 2})), 3);
  // A 96 x 50 latitude-longitude grid in strip order, then its triangles reversed within
  // runs of far-apart rows: order alone changes the count, the vertices stay.
  Tris strip;
  const std::int64_t nu = 96, nv = 50;
  for (std::int64_t j = 0; j < nv; ++j) {
    for (std::int64_t i = 0; i < nu; ++i) {
      const std::int64_t a = j * nu + i, b = j * nu + (i + 1) % nu, c = a + nu, d = b + nu;
      strip.push_back({a, c, b});
      strip.push_back({b, c, d});
    }
  }
  Tris scattered;  // every 37th triangle in turn: neighbours far apart in the stream
  for (std::size_t k = 0; k < 37; ++k) {
    for (std::size_t t = k; t < strip.size(); t += 37) scattered.push_back(strip[t]);
  }
  ASSERT_EQ(scattered.size(), strip.size());
  const std::int64_t ordered = scene::shaded_vertex_count(strip);
  EXPECT_GE(ordered, (nv + 1) * nu);  // every vertex at least once
  EXPECT_LT(ordered, 2 * (nv + 1) * nu);
  EXPECT_GT(scene::shaded_vertex_count(scattered), 2 * ordered);
  // The built-ins shade 0.56 (car) to 0.61 (tiger) per face; past 1.5 times that, a mesh's
  // re-shading is named (predict and plan), so the strip is not and the scattered order is.
  const std::array<double, 2> range = scene::builtin_shaded_per_face();
  EXPECT_NEAR(range[0], 912.0 / 1628, 1e-12);
  EXPECT_NEAR(range[1], 363.0 / 599, 1e-12);
  scene::MeshProperties m;
  m.faces = static_cast<std::int64_t>(strip.size());
  m.shaded_vertices = static_cast<double>(ordered);
  EXPECT_FALSE(scene::shades_past_builtins(m));
  m.shaded_vertices = static_cast<double>(scene::shaded_vertex_count(scattered));
  EXPECT_TRUE(scene::shades_past_builtins(m));
  m.shaded_vertices = 1.5 * range[1] * static_cast<double>(m.faces);  // at the line: not past
  EXPECT_FALSE(scene::shades_past_builtins(m));
  for (const auto& b : scene::builtin_mesh_properties()) {
    EXPECT_FALSE(scene::shades_past_builtins(b.properties)) << b.name;
  }
  EXPECT_FALSE(scene::shades_past_builtins(scene::MeshProperties{}));
}

TEST(MeshFeatures, SpecAndRowsFindTheirMesh) {
  scene::SceneSpec spec;
  spec.mesh = "tiger";
  spec.objects = 3;
  const scene::Features f = scene::features(spec);
  const scene::MeshProperties& tiger = *scene::find_builtin_mesh_properties("tiger");
  EXPECT_EQ(f.mesh.faces, 599);
  EXPECT_FALSE(f.mesh.closed);
  EXPECT_GT(f.mesh.boundary_edges, 0);
  const Observation o = scene_observation(0, 2, f.polygons, f.objects, 0, 57600, f.mesh);
  EXPECT_DOUBLE_EQ(o[Feature::kVolumeTriangles], 3 * tiger.volume_triangles);
  EXPECT_DOUBLE_EQ(o[Feature::kRasterTriangles], 3 * 599.0);
  EXPECT_DOUBLE_EQ(o[Feature::kVertices], 3.0 * tiger.vertices);
  // No view known: every object's volume is in view.
  EXPECT_DOUBLE_EQ(o[Feature::kVisibleVolumeTriangles], 3 * tiger.volume_triangles);
  // A closed mesh: half its faces past culling.
  EXPECT_DOUBLE_EQ(scene_observation(0, 1, 1628, 1, 0, 1)[Feature::kRasterTriangles], 814.0);
  // The casters in view: their share of the volume triangles, the vertices of every one.
  const Observation some = scene_observation(0, 2, 125 * 599, 125, 0, 57600, tiger,
                                               {.visible_objects = 21.5});
  EXPECT_DOUBLE_EQ(some[Feature::kVisibleVolumeTriangles], 21.5 * tiger.volume_triangles);
  EXPECT_DOUBLE_EQ(some[Feature::kVertices], 125.0 * tiger.vertices);
  EXPECT_DOUBLE_EQ(some[Feature::kVisibleTriangles], 21.5 * tiger.raster_triangles);
  // The pixels they fill: their bounding discs' times the share the tiger's silhouette
  // covers (0.15 of its disc; the car 0.21).
  const Observation covered = scene_observation(0, 2, 25 * 599, 25, 0, 57600, tiger,
                                                  {.visible_objects = 9.0, .object_pixels = 8000});
  EXPECT_DOUBLE_EQ(covered[Feature::kObjectPixels], 8000.0);
  EXPECT_DOUBLE_EQ(covered[Feature::kObjectFill], 8000.0 * tiger.projected_share);
  EXPECT_LT(tiger.projected_share, scene::find_builtin_mesh_properties("car")->projected_share);
  EXPECT_GT(tiger.projected_share, 0.0);
  // The pixels along their triangles' edges: 9 tigers' 5 391 triangles in view share the
  // fill, each about fill / triangles pixels, its edges the square root of that long.
  const double fill = 8000.0 * tiger.projected_share, drawn = 9.0 * tiger.raster_triangles;
  EXPECT_DOUBLE_EQ(covered[Feature::kEdgePixels], std::sqrt(drawn * fill));
  EXPECT_NEAR(covered[Feature::kEdgePixels], drawn * std::sqrt(fill / drawn), 1e-9 * fill);
  // The silhouettes: the mesh's expected edges and their length, times the objects.
  EXPECT_DOUBLE_EQ(o[Feature::kSilhouetteEdges], 3 * tiger.silhouette_edges);
  EXPECT_DOUBLE_EQ(o[Feature::kSideLength], 3 * tiger.side_length);
  // The tiger (open, 599 faces) and the car (closed, 1628) have the same silhouette.
  EXPECT_NEAR(tiger.silhouette_edges, scene::find_builtin_mesh_properties("car")->silhouette_edges,
              0.2);
  // Nothing in view, or no fill known: no edges.
  EXPECT_EQ(o[Feature::kEdgePixels], 0.0);
  EXPECT_EQ(scene_observation(0, 2, 25 * 599, 25, 0, 57600, tiger,
                              {.visible_objects = 0.0, .object_pixels = 0})[Feature::kEdgePixels],
            0.0);
  // In the lights' cube maps: every face a caster reaches sets up all its triangles (both
  // sides), and its silhouette fills its share of the texels its disc covers.
  const Observation cubed = scene_observation(
      0, 2, 25 * 599, 25, 0, 57600, tiger,
      {.visible_objects = 9.0, .object_pixels = 8000, .cube_faces = 70.0, .cube_texels = 4.0e5});
  EXPECT_DOUBLE_EQ(cubed[Feature::kCubeTriangles], 70.0 * 599);
  EXPECT_DOUBLE_EQ(cubed[Feature::kCubeTexels], 4.0e5 * tiger.projected_share);
  EXPECT_EQ(covered[Feature::kCubeTriangles], 0.0);
  // The texels along the triangles' edges set up there: sqrt(triangles x texels).
  EXPECT_DOUBLE_EQ(cubed[Feature::kCubeEdgeTexels],
                   std::sqrt(70.0 * 599 * 4.0e5 * tiger.projected_share));
  EXPECT_EQ(covered[Feature::kCubeEdgeTexels], 0.0);
  // The volumes' side quads: the extrusions' span times the silhouette's length (edges
  // times span for their slivers' walk, kVolumeSpan).
  const Observation spanned = scene_observation(0, 2, 25 * 599, 25, 0, 57600, tiger,
                                                  {.volume_span_px = 3000.0});
  EXPECT_DOUBLE_EQ(spanned[Feature::kVolumeSideSpan], 3000.0 * tiger.side_length);
  EXPECT_DOUBLE_EQ(spanned[Feature::kVolumeSpan], 3000.0 * tiger.silhouette_edges);
  // Illumination low: only the shaded lights' cube maps are drawn.
  const Observation low_cubed = part_observation(
      scene_observation(0, 16, 599, 1, 0, 57600, tiger,
                        {.visible_objects = 1.0, .object_pixels = 3000, .cube_faces = 24.0,
                         .cube_texels = 1.6e5}),
      "shadows.shadow_map", true);
  EXPECT_DOUBLE_EQ(low_cubed[Feature::kCubeTriangles], 24.0 * 599 * 8 / 16);
  EXPECT_DOUBLE_EQ(low_cubed[Feature::kCubeTexels], 1.6e5 * tiger.projected_share * 8 / 16);
  EXPECT_NEAR(low_cubed[Feature::kCubeEdgeTexels],
              std::sqrt(24.0 * 599 * 1.6e5 * tiger.projected_share) * 8 / 16, 1e-6);
  const Observation low_spanned = part_observation(
      scene_observation(0, 16, 599, 1, 0, 57600, tiger, {.volume_span_px = 4000.0}),
      "shadows.depth_fail", true);
  EXPECT_DOUBLE_EQ(low_spanned[Feature::kVolumeSideSpan], 4000.0 * tiger.side_length * 8 / 16);
  const Observation past = scene_observation(0, 2, 4 * 599, 4, 0, 57600, tiger,
                                               {.visible_objects = 9.0});
  EXPECT_DOUBLE_EQ(past[Feature::kVisibleVolumeTriangles], 4 * tiger.volume_triangles);
  // A row by name, by face count, or estimated for an unknown mesh (closed, genus 0).
  EXPECT_EQ(mesh_for_row("car", 1628).edges, 2442);
  EXPECT_EQ(mesh_for_row("", 4136).vertices, scene::find_builtin_mesh_properties("shapes")->vertices);
  const scene::MeshProperties unknown = mesh_for_row("/no/such/mesh.obj", 1000);
  EXPECT_TRUE(unknown.closed);
  EXPECT_EQ(unknown.edges, 1500);
  EXPECT_EQ(unknown.vertices, 502);
  EXPECT_GT(unknown.silhouette_edges, 0);
  EXPECT_DOUBLE_EQ(unknown.volume_triangles, 1000 + 2 * unknown.silhouette_edges);
  // Shaded as the built-ins are per vertex (1.08-1.20).
  EXPECT_GT(unknown.shaded_vertices, 1.05 * 502);
  EXPECT_LT(unknown.shaded_vertices, 1.25 * 502);
  EXPECT_EQ(scene::estimated_mesh_properties(0).faces, 0);
  EXPECT_EQ(scene::estimated_mesh_properties(0).silhouette_edges, 0);
  // Its silhouette's length: the closed built-ins' mean, whatever its faces.
  const double closed_mean = (scene::find_builtin_mesh_properties("car")->side_length +
                              scene::find_builtin_mesh_properties("shapes")->side_length +
                              scene::find_builtin_mesh_properties("battleship")->side_length) /
                             3;
  EXPECT_NEAR(unknown.side_length, closed_mean, 1e-12);
  EXPECT_NEAR(mesh_for_row("", 90000).side_length, closed_mean, 1e-12);
}

// A stencil-volume algorithm whose per-light cost is the volume's triangles (the open
// tiger's two-sided caps cost twice its faces) plus fill: exact rows over the four
// built-in meshes. Held out by whole meshes, a form in polygons cannot know the tiger's
// volume is as large as the car's; the volume-triangle form is chosen and predicts each
// held-out mesh within 1% median and 2% p95, and an unmeasured light count within 1%.
TEST(MeshFeatures, VolumeTriangleLawIsRecoveredHeldOutByMesh) {
  auto base = [](double lights, double pixels, double polygons) {
    return 0.4 + 2e-6 * pixels + 1e-6 * lights * pixels + 2e-6 * lights * polygons;
  };
  auto volumes = [](double lights, double pixels, double volume_triangles) {
    return 0.05 * lights + 4e-4 * lights * volume_triangles + 2e-7 * lights * pixels;
  };
  std::vector<measure::FlatSummary> rows;
  for (const scene::BuiltinMeshProperties& b : scene::builtin_mesh_properties()) {
    const auto faces = static_cast<double>(b.properties.faces);
    for (int lights : {1, 2, 4, 8, 16}) {
      for (std::int64_t px : {57600, 230400}) {
        const double p = static_cast<double>(px);
        const double frame = base(lights, p, faces);
        rows.push_back(synthetic_row("frame.base", lights, px, b.properties.faces, frame));
        rows.push_back(synthetic_row("shadows.depth_fail", lights, px, b.properties.faces,
                           frame + volumes(lights, p, b.properties.volume_triangles)));
      }
    }
  }
  const ModelsFile m = fit_models(rows, "synthetic");
  const VariantModel& v = m.variants.at("shadows.depth_fail");
  bool has_volume_term = false;
  for (const BasisTerm& t : v.fit.terms) has_volume_term |= t.name == "lights*volume_triangles";
  EXPECT_TRUE(has_volume_term) << v.form << ": " << v.fit.brief();
  EXPECT_EQ(v.cv_meshes.folds, 4);
  EXPECT_LT(v.cv_meshes.median_abs_rel_error, 0.01) << v.fit.brief();
  EXPECT_LT(v.cv_meshes.p95_abs_rel_error, 0.02) << v.fit.brief();
  scene::SceneSpec spec;
  spec.width = 320;
  spec.height = 180;
  spec.mesh = "tiger";
  spec.dynamic_lights = 3;
  spec.effects[scene::Subsystem::kShadows] = {false, "depth_fail"};
  const FramePrediction pr = predict_frame(m, spec);
  const double truth =
      base(3, 57600, 599) + volumes(3, 57600, scene::find_builtin_mesh_properties("tiger")->volume_triangles);
  EXPECT_NEAR(pr.frame_ms, truth, 0.01 * truth);
}

}  // namespace
}  // namespace frameplan::model
