// The shadow algorithms' CPU kernels: SSE2 silhouettes give exactly the scalar result,
// the octree's frustum query returns every triangle that can be seen, the reference ray
// caster agrees with brute force, the factory's contract.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>

#include "frameplan/render/edge_adjacency.h"
#include "frameplan/render/mesh.h"
#include "frameplan/render/shadows/angular_table.h"
#include "frameplan/render/shadows/depth_edges.h"
#include "frameplan/render/shadows/factory.h"
#include "frameplan/render/shadows/octree.h"
#include "frameplan/render/shadows/reference_raycast.h"
#include "frameplan/render/shadows/silhouette.h"

namespace frameplan::render {
namespace {

std::uint64_t splitmix(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
float uniform(std::uint64_t& s, float lo, float hi) {
  return lo + (hi - lo) * static_cast<float>(splitmix(s) >> 40) / 16777216.0f;
}

TEST(ShadowKernels, Sse2SilhouetteIsExactlyScalar) {
  for (const auto& builtin : scene::kBuiltinMeshes) {
    Mesh mesh = make_builtin_mesh(builtin.name);
    fit_mesh_to_room(mesh, 100.0f);
    const EdgeAdjacency adjacency = build_edge_adjacency(mesh);
    const FacePlanes planes = make_face_planes(mesh.positions, mesh.triangles);
    const SilhouetteEdges edges = make_silhouette_edges(mesh, adjacency);
    std::uint64_t seed = 42;
    for (int trial = 0; trial < 200; ++trial) {
      // Lights far and near, some on a face's plane (exact ties must agree too).
      glm::vec3 light(uniform(seed, -30, 30), uniform(seed, -30, 30), uniform(seed, -30, 30));
      if (trial % 10 == 0) light = mesh.positions[static_cast<std::size_t>(trial) % mesh.positions.size()];
      for (bool two_sided : {false, true}) {
        std::vector<std::uint8_t> lit_a, lit_b;
        std::vector<SilhouetteEdge> a, b;
        extract_silhouette(SilhouetteKernel::kScalar, planes, edges, light, two_sided, lit_a, a);
        extract_silhouette(SilhouetteKernel::kSse2, planes, edges, light, two_sided, lit_b, b);
        ASSERT_EQ(lit_a, lit_b) << builtin.name << " trial " << trial;
        ASSERT_EQ(a, b) << builtin.name << " trial " << trial;
        if (!two_sided && adjacency.closed_and_oriented()) {
          // A closed mesh seen from outside has a silhouette, each edge once.
          for (const SilhouetteEdge& e : a) ASSERT_EQ(std::abs(e.multiplicity), 1);
        }
      }
    }
  }
}

TEST(ShadowKernels, OpenMeshBoundaryEdgesAreAlwaysSilhouettes) {
  Mesh mesh = make_builtin_mesh("tiger");
  const EdgeAdjacency adjacency = build_edge_adjacency(mesh);
  ASSERT_GT(adjacency.boundary_edges, 0);
  const FacePlanes planes = make_face_planes(mesh.positions, mesh.triangles);
  const SilhouetteEdges edges = make_silhouette_edges(mesh, adjacency);
  std::vector<std::uint8_t> lit;
  std::vector<SilhouetteEdge> out;
  extract_silhouette(SilhouetteKernel::kSse2, planes, edges, glm::vec3(3, 20, -7), true, lit, out);
  std::set<std::uint32_t> found;
  for (const SilhouetteEdge& e : out) found.insert(e.edge);
  for (std::size_t i = 0; i < adjacency.edges.size(); ++i) {
    if (adjacency.edges[i].face1 == EdgeAdjacency::kNoFace) {
      EXPECT_TRUE(found.count(static_cast<std::uint32_t>(i))) << "boundary edge " << i;
    }
  }
}

TEST(ShadowKernels, OctreeQueryKeepsEveryTriangleInTheFrustum) {
  std::uint64_t seed = 7;
  std::vector<glm::vec4> vertices;
  for (int t = 0; t < 3000; ++t) {
    const glm::vec3 c(uniform(seed, -50, 50), uniform(seed, -50, 50), uniform(seed, -50, 50));
    for (int k = 0; k < 3; ++k) {
      vertices.emplace_back(c + glm::vec3(uniform(seed, -3, 3), uniform(seed, -3, 3), uniform(seed, -3, 3)), 1.0f);
    }
  }
  TriangleOctree octree;
  std::vector<glm::vec4> sorted;
  octree.build(vertices, 16, 6, sorted);
  ASSERT_EQ(sorted.size(), vertices.size());
  EXPECT_GT(octree.nodes().size(), 50u);
  const glm::mat4 view_proj = glm::perspective(glm::radians(50.0f), 16.0f / 9.0f, 0.05f, 200.0f) *
                              glm::lookAt(glm::vec3(0, 0, 60), glm::vec3(0, 0, 0), glm::vec3(0, 1, 0));
  const auto planes = frustum_side_planes(view_proj);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ranges;
  octree.query(planes, ranges);
  std::vector<std::uint8_t> drawn(sorted.size() / 3, 0);
  std::size_t drawn_count = 0;
  for (auto [first, count] : ranges) {
    ASSERT_EQ(first % 3, 0u);
    for (std::uint32_t v = first; v < first + count; v += 3) {
      drawn[v / 3] = 1;
      ++drawn_count;
    }
  }
  // Every triangle with a vertex strictly inside the frustum (in front of the eye) is drawn.
  std::size_t visible = 0;
  for (std::size_t t = 0; t < drawn.size(); ++t) {
    bool inside = false;
    for (int k = 0; k < 3; ++k) {
      const glm::vec4 clip = view_proj * sorted[3 * t + k];
      if (clip.w > 0 && std::abs(clip.x) < clip.w && std::abs(clip.y) < clip.w) inside = true;
    }
    if (inside) {
      ++visible;
      EXPECT_TRUE(drawn[t]) << "triangle " << t;
    }
  }
  EXPECT_GT(visible, 100u);
  EXPECT_LT(drawn_count, drawn.size());  // and some are culled
}

TEST(ShadowKernels, RaycasterAgreesWithBruteForce) {
  Mesh mesh = make_builtin_mesh("shapes");
  fit_mesh_to_room(mesh, 100.0f);
  std::vector<ObjectInstance> objects(2);
  objects[1].world_from_object = glm::translate(glm::mat4(1.0f), glm::vec3(9, 0, 0));
  const ReferenceRaycaster bvh(mesh, objects);
  ASSERT_EQ(bvh.triangle_count(), 2 * mesh.triangles.size());
  std::uint64_t seed = 3;
  int blocked = 0;
  for (int i = 0; i < 200; ++i) {
    const glm::vec3 from(uniform(seed, -15, 25), uniform(seed, -10, 10), uniform(seed, -10, 10));
    const glm::vec3 to(uniform(seed, -15, 25), uniform(seed, -10, 10), uniform(seed, -10, 10));
    ReferenceRaycaster one_by_one;
    bool brute = false;
    for (const ObjectInstance& o : objects) {
      for (const auto& t : mesh.triangles) {
        Mesh single;
        for (int k = 0; k < 3; ++k) {
          single.positions.push_back(glm::vec3(o.world_from_object * glm::vec4(mesh.positions[t[k]], 1)));
        }
        single.triangles.push_back({0, 1, 2});
        const std::vector<ObjectInstance> identity(1);
        if (ReferenceRaycaster(single, identity).occluded(from, to, 0.01f)) brute = true;
        if (brute) break;
      }
      if (brute) break;
    }
    EXPECT_EQ(bvh.occluded(from, to, 0.01f), brute) << i;
    blocked += brute ? 1 : 0;
  }
  EXPECT_GT(blocked, 10);
  EXPECT_LT(blocked, 190);
}

// McCool's edge detection: a square occluder at one distance in front of a farther
// plateau with a step; cells are continuous inside each, and the boundary edges run along
// the occluder's outline, the step and the face border.
TEST(ShadowKernels, DepthEdgeDetection) {
  const int size = 16;
  std::vector<float> face(size * size, kNoOccluder);
  for (int j = 4; j < 12; ++j) {
    for (int i = 4; i < 12; ++i) face[static_cast<std::size_t>(j) * size + i] = 10.0f;
  }
  std::vector<std::uint8_t> cells;
  const std::int64_t edges = detect_depth_edges(face, size, 4.0f, cells);
  ASSERT_EQ(cells.size(), 15u * 15u);
  int continuous = 0;
  for (std::uint8_t c : cells) continuous += c;
  EXPECT_EQ(continuous, 7 * 7);  // the 8x8 texels' 7x7 cells
  EXPECT_EQ(edges, 4 * 7);       // their outline
  // A depth step inside the square splits it: cells across the step are not continuous.
  for (int j = 4; j < 12; ++j) {
    for (int i = 8; i < 12; ++i) face[static_cast<std::size_t>(j) * size + i] = 20.0f;
  }
  const std::int64_t split = detect_depth_edges(face, size, 4.0f, cells);
  continuous = 0;
  for (std::uint8_t c : cells) continuous += c;
  EXPECT_EQ(continuous, 2 * 7 * 3);  // 3 cell columns on each side, 7 rows
  EXPECT_EQ(split, 2 * (2 * 7 + 2 * 3));
  // A gentle slope (well under the tolerance) stays continuous.
  for (int j = 4; j < 12; ++j) {
    for (int i = 4; i < 12; ++i) face[static_cast<std::size_t>(j) * size + i] = 10.0f + 0.1f * static_cast<float>(i);
  }
  detect_depth_edges(face, size, 4.0f, cells);
  continuous = 0;
  for (std::uint8_t c : cells) continuous += c;
  EXPECT_EQ(continuous, 49);
}

// A closed, outward-oriented cube of edge 2 centred on the origin.
Mesh unit_cube() {
  Mesh m;
  m.name = "cube";
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 p((i & 1) ? 1.0f : -1.0f, (i & 2) ? 1.0f : -1.0f, (i & 4) ? 1.0f : -1.0f);
    m.positions.push_back(p);
    m.normals.push_back(glm::normalize(p));
  }
  // Two triangles per face, counter-clockwise seen from outside.
  m.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                 {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return m;
}

// Thakur's angular table: a cube 10 units down +z from the light covers the cells around
// +z with its near face's far corners (sqrt(83)), and nothing else; directions just
// inside and outside its angular extent (atan(1/9) = 6.3 degrees) land on either side.
TEST(ShadowKernels, ThakurAngularTableCoversExactlyTheCastersSpans) {
  const Mesh cube = unit_cube();
  const EdgeAdjacency adjacency = build_edge_adjacency(cube);
  ASSERT_TRUE(adjacency.closed_and_oriented());
  AngularTable table(cube, adjacency, 256);
  const glm::mat4 at_z10 = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 10));
  const glm::vec3 light(0.0f);
  EXPECT_EQ(table.add_caster(at_z10, light), 4);  // the ridge: the near face's 4 edges
  EXPECT_EQ(table.spans(), 2);                    // the near face's two triangles
  EXPECT_NEAR(table.lookup({0, 0, 1}), std::sqrt(83.0f), 1e-4f);
  const float inside = std::tan(glm::radians(5.5f)), outside = std::tan(glm::radians(7.0f));
  EXPECT_LT(table.lookup({inside, 0, 1}), AngularTable::kEmpty);
  EXPECT_LT(table.lookup({0, -inside, 1}), AngularTable::kEmpty);
  EXPECT_EQ(table.lookup({outside, 0, 1}), AngularTable::kEmpty);
  EXPECT_EQ(table.lookup({0, 0, -1}), AngularTable::kEmpty);
  EXPECT_EQ(table.lookup({1, 0, 0}), AngularTable::kEmpty);
  // Only the +Z face (index 4) holds spans.
  for (int f = 0; f < 6; ++f) {
    const auto& cells = table.face(f);
    const bool any = std::any_of(cells.begin(), cells.end(), [](float c) { return c < AngularTable::kEmpty; });
    EXPECT_EQ(any, f == 4) << "face " << f;
  }
  // A second caster nearer the light wins its cells; clear() empties everything.
  EXPECT_EQ(table.add_caster(glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 5)), light), 4);
  EXPECT_NEAR(table.lookup({0, 0, 1}), std::sqrt(18.0f), 1e-4f);
  table.clear();
  EXPECT_EQ(table.spans(), 0);
  EXPECT_EQ(table.lookup({0, 0, 1}), AngularTable::kEmpty);
  // Each cube face lands on its GL face: a caster down -x fills face 1 only.
  table.add_caster(glm::translate(glm::mat4(1.0f), glm::vec3(-10, 0, 0)), light);
  for (int f = 0; f < 6; ++f) {
    const auto& cells = table.face(f);
    EXPECT_EQ(std::any_of(cells.begin(), cells.end(), [](float c) { return c < AngularTable::kEmpty; }), f == 1);
  }
  EXPECT_THROW(AngularTable(cube, adjacency, 8), std::invalid_argument);
}

// The table's rasteriser finds each row's covered run from the edges' crossings; the
// cells it covers must be exactly those whose centre passes the three edge tests, the
// definition angular_table.h states. Checked cell by cell against that definition on a
// soup of random triangles (an open mesh, so every triangle is a span), with thin and
// large ones, cropped faces and a clear() between two rounds.
TEST(ShadowKernels, ThakurAngularTableCoversTheCellsWhoseCentreIsInside) {
  std::mt19937 rng(20261223);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  const int size = 64;
  auto soup = [&](int count) {
    Mesh m;
    for (int t = 0; t < count; ++t) {
      const glm::vec3 centre(unit(rng) * 8.0f, unit(rng) * 8.0f, unit(rng) * 8.0f);
      const float extent = t % 4 == 0 ? 6.0f : 1.5f;  // a quarter of them large
      const auto base = static_cast<std::uint32_t>(m.positions.size());
      for (int k = 0; k < 3; ++k) {
        glm::vec3 p = centre + glm::vec3(unit(rng), unit(rng), unit(rng)) * extent;
        if (t % 7 == 0 && k == 2) p = m.positions[base] + 0.01f * (m.positions[base + 1] - m.positions[base]);
        m.positions.push_back(p);
        m.normals.emplace_back(0.0f, 0.0f, 1.0f);
      }
      m.triangles.push_back({base, base + 1, base + 2});
    }
    return m;
  };
  // The definition, cell by cell: every face and crop, every triangle, every cell centre.
  auto expected = [&](const Mesh& m, glm::vec3 light, const std::array<std::array<float, 4>, 6>& crops) {
    std::array<std::vector<float>, 6> faces;
    for (int f = 0; f < 6; ++f) {
      faces[static_cast<std::size_t>(f)].assign(static_cast<std::size_t>(size * size), AngularTable::kEmpty);
      const auto& c = crops[static_cast<std::size_t>(f)];
      if (!(c[0] < c[1] && c[2] < c[3])) continue;
      for (const auto& t : m.triangles) {
        float px[3], py[3], far = 0.0f;
        bool front = true;
        for (int k = 0; k < 3; ++k) {
          const glm::vec3 d = m.positions[t[static_cast<std::size_t>(k)]] - light;
          far = std::max(far, glm::length(d));
          float ma = 0, sc = 0, tc = 0;
          cube_face_coords(f, d, ma, sc, tc);
          if (!(ma > 1.0e-4f)) front = false;
          px[k] = (sc / ma - c[0]) / (c[1] - c[0]) * static_cast<float>(size);
          py[k] = (tc / ma - c[2]) / (c[3] - c[2]) * static_cast<float>(size);
        }
        const float area = (px[1] - px[0]) * (py[2] - py[0]) - (py[1] - py[0]) * (px[2] - px[0]);
        if (!front || area == 0.0f) continue;
        const float sign = area > 0.0f ? 1.0f : -1.0f;
        for (int y = 0; y < size; ++y) {
          for (int x = 0; x < size; ++x) {
            const float cx = static_cast<float>(x) + 0.5f, cy = static_cast<float>(y) + 0.5f;
            bool in = true;
            for (int k = 0; k < 3 && in; ++k) {
              const int j = (k + 1) % 3;
              in = sign * ((px[j] - px[k]) * (cy - py[k]) - (py[j] - py[k]) * (cx - px[k])) >= 0.0f;
            }
            float& cell = faces[static_cast<std::size_t>(f)][static_cast<std::size_t>(y * size + x)];
            if (in) cell = std::min(cell, far);
          }
        }
      }
    }
    return faces;
  };
  for (int round = 0; round < 2; ++round) {
    const Mesh m = soup(round == 0 ? 120 : 40);
    const EdgeAdjacency adjacency = build_edge_adjacency(m);
    ASSERT_FALSE(adjacency.closed_and_oriented());
    AngularTable table(m, adjacency, size);
    const glm::vec3 light(unit(rng), unit(rng), unit(rng));
    std::array<std::array<float, 4>, 6> crops;
    for (int f = 0; f < 6; ++f) {
      // Whole, cropped, or left out.
      auto& c = crops[static_cast<std::size_t>(f)];
      c = f % 3 == 0 ? std::array<float, 4>{-1.0f, 1.0f, -1.0f, 1.0f}
          : f % 3 == 1 ? std::array<float, 4>{-0.3f, 0.45f, -0.6f, 0.1f}
                       : std::array<float, 4>{0.2f, 0.2f, -1.0f, 1.0f};
      if (round == 1) std::swap(c, crops[static_cast<std::size_t>((f + 1) % 6)]);
    }
    for (int f = 0; f < 6; ++f) {
      const auto& c = crops[static_cast<std::size_t>(f)];
      table.set_face_crop(f, c[0], c[1], c[2], c[3]);
    }
    // Twice over one table: the second pass after clear() must not see the first's cells.
    for (int pass = 0; pass < 2; ++pass) {
      const glm::vec3 at = pass == 0 ? light : light + glm::vec3(0.5f, -0.25f, 0.75f);
      table.clear();
      table.add_caster(glm::mat4(1.0f), at);
      const auto want = expected(m, at, crops);
      for (int f = 0; f < 6; ++f) {
        const auto& got = table.face(f);
        int differ = 0, covered = 0;
        for (std::size_t i = 0; i < got.size(); ++i) {
          differ += got[i] != want[static_cast<std::size_t>(f)][i];
          covered += want[static_cast<std::size_t>(f)][i] < AngularTable::kEmpty;
        }
        EXPECT_EQ(differ, 0) << "round " << round << " pass " << pass << " face " << f << " (" << covered
                             << " cells covered)";
      }
    }
  }
}

TEST(ShadowFactory, NoneIsNullAndUnknownIsNamed) {
  EXPECT_EQ(make_shadow_technique("none"), nullptr);
  for (std::string_view v : implemented_shadow_variants()) {
    auto t = make_shadow_technique(v);
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(t->variant_id(), v);
  }
  // thakur (the sixth algorithm) is built now, with its angular table size validated.
  {
    auto t = make_shadow_technique("thakur");
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(t->variant_id(), "thakur");
    ShadowSettings small;
    small.thakur_table_size = 8;
    EXPECT_NE(small.validate(), "ok");
    EXPECT_THROW(make_shadow_technique("thakur", small), std::invalid_argument);
    EXPECT_EQ(ShadowSettings{}.thakur_table_size, 256);
  }
  try {
    make_shadow_technique("heidmann");
    FAIL();
  } catch (const std::invalid_argument& e) {
    // An unknown id is named, with the ids that are built (thakur among them).
    EXPECT_NE(std::string(e.what()).find("heidmann"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("thakur"), std::string::npos);
  }
  ShadowSettings bad;
  bad.shadow_map_size = 300;
  EXPECT_NE(bad.validate(), "ok");
  EXPECT_THROW(make_shadow_technique("shadow_map", bad), std::invalid_argument);
  EXPECT_EQ(ShadowSettings{}.validate(), "ok");
  EXPECT_EQ(ShadowSettings{}.shadow_map_size, 512);
}

}  // namespace
}  // namespace frameplan::render
