// The per-mesh properties the cost models use (scene/mesh_properties.h) are the real
// meshes': the table in model/scene is recomputed from make_builtin_mesh, its
// counts against the renderer's edge adjacency, its expectations against the renderer's
// own silhouette extraction and shadow-volume builder over many light directions, and,
// as a check of what the models assume, against the lights of the benchmark scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "frameplan/render/edge_adjacency.h"
#include "frameplan/render/mesh.h"
#include "frameplan/render/scene_script.h"
#include "frameplan/scene/mesh_properties.h"
#include "frameplan/scene/scene_spec.h"
#include "shadows/shadow_volume.h"

namespace frameplan::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

Mesh fitted(const char* name) {
  Mesh m = make_builtin_mesh(name);
  fit_mesh_to_room(m, 100.0f);  // as the renderer draws it (angles do not change)
  return m;
}

scene::MeshProperties computed(const Mesh& m) {
  std::vector<std::array<double, 3>> positions;
  for (const glm::vec3& p : m.positions) positions.push_back({p.x, p.y, p.z});
  std::vector<std::array<std::int64_t, 3>> triangles;
  for (const auto& t : m.triangles) triangles.push_back({t[0], t[1], t[2]});
  return scene::mesh_properties(positions, triangles);
}

// The mean silhouette edges and volume triangles per light of the renderer's builder.
struct Counts {
  double silhouette_edges = 0;
  double volume_triangles = 0;
};
Counts builder_counts(const Mesh& mesh, const EdgeAdjacency& adjacency,
                      const std::vector<ObjectInstance>& objects,
                      const std::vector<glm::vec3>& lights) {
  ShadowGeometry geometry;
  geometry.mesh = &mesh;
  geometry.adjacency = &adjacency;
  geometry.objects = objects;
  shadows::VolumeBuilder builder;
  builder.setup(geometry);
  std::vector<glm::vec4> out;
  out.reserve(builder.max_vertices());
  Counts c;
  for (const glm::vec3& light : lights) {
    out.clear();
    c.silhouette_edges += static_cast<double>(builder.build(light, SilhouetteKernel::kScalar, 0.0f, out));
    c.volume_triangles += static_cast<double>(out.size() / 3);
  }
  const double per = static_cast<double>(lights.size() * objects.size());
  c.silhouette_edges /= per;
  c.volume_triangles /= per;
  return c;
}

TEST(MeshProperties, TableIsTheRealMeshes) {
  for (const scene::BuiltinMesh& b : scene::kBuiltinMeshes) {
    const Mesh m = fitted(b.name);
    const EdgeAdjacency a = build_edge_adjacency(m);
    const scene::MeshProperties* table = scene::find_builtin_mesh_properties(b.name);
    ASSERT_NE(table, nullptr) << b.name;
    const scene::MeshProperties c = computed(m);
    // The table line this mesh should have, to paste when it changes.
    char line[200];
    std::snprintf(line, sizeof line,
                  "{\"%s\", {%lld, %lld, %lld, %lld, %s, %.2f, %.2f, %.1f, %.4f, %.0f, %.3f}},",
                  b.name,
                  static_cast<long long>(c.faces), static_cast<long long>(c.vertices),
                  static_cast<long long>(c.edges), static_cast<long long>(c.boundary_edges),
                  c.closed ? "true" : "false", c.silhouette_edges, c.volume_triangles,
                  c.raster_triangles, c.projected_share, c.shaded_vertices, c.side_length);
    // Counts: exactly the renderer's (the computation's edges are render's edge records).
    EXPECT_EQ(table->faces, m.triangle_count()) << line;
    EXPECT_EQ(table->faces, b.faces) << line;
    EXPECT_EQ(table->vertices, static_cast<std::int64_t>(m.positions.size())) << line;
    EXPECT_EQ(table->edges, static_cast<std::int64_t>(a.edges.size())) << line;
    EXPECT_EQ(table->boundary_edges, a.boundary_edges) << line;
    EXPECT_EQ(table->closed, a.closed_and_oriented()) << line;
    EXPECT_EQ(table->closed, b.closed) << line;
    EXPECT_EQ(c.edges, static_cast<std::int64_t>(a.edges.size())) << line;
    EXPECT_EQ(c.boundary_edges, a.boundary_edges) << line;
    EXPECT_EQ(c.closed, a.closed_and_oriented()) << line;
    // Expectations: the table keeps two decimals.
    EXPECT_NEAR(table->silhouette_edges, c.silhouette_edges, 0.006) << line;
    EXPECT_NEAR(table->volume_triangles, c.volume_triangles, 0.006) << line;
    EXPECT_NEAR(table->raster_triangles, c.raster_triangles, 0.06) << line;
    EXPECT_NEAR(table->projected_share, c.projected_share, 6e-5) << line;
    EXPECT_EQ(table->shaded_vertices, c.shaded_vertices) << line;
    EXPECT_NEAR(table->side_length, c.side_length, 6e-4) << line;
    std::printf("%s\n", line);
  }
}

// Directions on a Fibonacci sphere: close to uniform, the same on every run. The light
// is 10^4 bounding radii away, so it is directional to float precision.
std::vector<glm::vec3> far_lights(int n) {
  std::vector<glm::vec3> out;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double y = 1.0 - (i + 0.5) * 2.0 / n;
    const double r = std::sqrt(1.0 - y * y);
    const double a = golden * i;
    out.push_back(4.0e4f * glm::vec3(static_cast<float>(r * std::cos(a)), static_cast<float>(y),
                                     static_cast<float>(r * std::sin(a))));
  }
  return out;
}

TEST(MeshProperties, ExpectationsAreTheRenderersCountsOverLightDirections) {
  for (const scene::BuiltinMesh& b : scene::kBuiltinMeshes) {
    const Mesh m = fitted(b.name);
    const EdgeAdjacency a = build_edge_adjacency(m);
    const scene::MeshProperties* table = scene::find_builtin_mesh_properties(b.name);
    const Counts c = builder_counts(m, a, {ObjectInstance{}}, far_lights(4096));
    std::printf("%-10s silhouette edges per light: builder %.2f, table %.2f; volume triangles: "
                "builder %.1f, table %.1f\n",
                b.name, c.silhouette_edges, table->silhouette_edges, c.volume_triangles,
                table->volume_triangles);
    // 4096 directions integrate the indicator of each edge's lune to well under 1%.
    EXPECT_NEAR(c.silhouette_edges, table->silhouette_edges, 0.01 * table->silhouette_edges)
        << b.name;
    EXPECT_NEAR(c.volume_triangles, table->volume_triangles, 0.01 * table->volume_triangles)
        << b.name;
  }
}

// What the models assume: the benchmark scenes' point lights (seeded positions above the
// mesh, moving; objects with random yaws) see about the expected silhouette. Measured
// here with the renderer's builder over four seconds of frames.
TEST(MeshProperties, BenchmarkScenesSeeAboutTheExpectedSilhouette) {
  for (const scene::BuiltinMesh& b : scene::kBuiltinMeshes) {
    Mesh m = make_builtin_mesh(b.name);
    fit_mesh_to_room(m, 100.0f);
    const EdgeAdjacency a = build_edge_adjacency(m);
    const scene::MeshProperties* table = scene::find_builtin_mesh_properties(b.name);
    scene::SceneSpec spec;
    spec.mesh = b.name;
    spec.width = 320;
    spec.height = 180;
    spec.static_lights = 0;
    spec.dynamic_lights = 16;
    const SceneScript script(spec);
    std::vector<glm::vec3> lights;
    std::vector<PointLight> frame_lights(16);
    for (std::int64_t frame = 0; frame < 240; frame += 8) {
      script.lights(frame, frame_lights);
      for (const PointLight& l : frame_lights) lights.push_back(l.position);
    }
    const Counts c = builder_counts(m, a, script.objects(), lights);
    const double s = c.silhouette_edges / table->silhouette_edges;
    const double v = c.volume_triangles / table->volume_triangles;
    std::printf("%-10s benchmark lights / table: silhouette edges %.3f, volume triangles %.3f\n",
                b.name, s, v);
    // Measured when written: silhouettes 0.97-1.01, volume triangles 0.92-1.00.
    EXPECT_NEAR(s, 1.0, 0.06) << b.name;
    EXPECT_NEAR(v, 1.0, 0.10) << b.name;
  }
}

}  // namespace
}  // namespace frameplan::render
