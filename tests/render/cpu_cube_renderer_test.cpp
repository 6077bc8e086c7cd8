// The CPU cube map renderer (reflection.medium, CLAIMS.md RR): geometry lands on the GL
// face and texel the cube map convention says, output is independent of the thread
// count, clipping handles triangles crossing the camera, the room fills every face.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <utility>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include <glm/ext/matrix_transform.hpp>
#include <glm/geometric.hpp>

#include "frameplan/render/mesh.h"
#include "frameplan/render/reflection/cpu_cube_renderer.h"
#include "frameplan/render/scene_script.h"

namespace frameplan::render {
namespace {

using Rgb = std::array<int, 3>;

// The GL spec's table (4.5 core, table 8.19), restated independently of the renderer:
// for face f the direction of texel coordinates (sc, tc) in [-1, 1] is
// major + sc * s_axis + tc * t_axis.
struct FaceBasis {
  glm::vec3 major, s_axis, t_axis;
};
const FaceBasis kGlFaces[6] = {
    {{1, 0, 0}, {0, 0, -1}, {0, -1, 0}},  {{-1, 0, 0}, {0, 0, 1}, {0, -1, 0}},
    {{0, 1, 0}, {1, 0, 0}, {0, 0, 1}},    {{0, -1, 0}, {1, 0, 0}, {0, 0, -1}},
    {{0, 0, 1}, {1, 0, 0}, {0, -1, 0}},   {{0, 0, -1}, {-1, 0, 0}, {0, -1, 0}},
};

glm::vec3 texel_direction(int face, int col, int row, int n) {
  const float sc = 2.0f * (static_cast<float>(col) + 0.5f) / static_cast<float>(n) - 1.0f;
  const float tc = 2.0f * (static_cast<float>(row) + 0.5f) / static_cast<float>(n) - 1.0f;
  const FaceBasis& f = kGlFaces[face];
  return f.major + sc * f.s_axis + tc * f.t_axis;
}

Rgb texel(const std::vector<std::uint8_t>& rgba, int n, int face, int col, int row) {
  const std::size_t i = ((static_cast<std::size_t>(face) * n + row) * n + col) * 4;
  return {rgba[i], rgba[i + 1], rgba[i + 2]};
}

Rgb room_color_unlit() {  // ambient 1, no lights: the albedo itself
  const glm::vec3 a = CpuCubeRenderer::kRoomAlbedo;
  auto b = [](float c) { return static_cast<int>(c * 255.0f + 0.5f); };
  return {b(a.r), b(a.g), b(a.b)};
}

Mesh unit_cube() {  // half-extent 1
  Mesh m;
  m.name = "cube";
  for (int i = 0; i < 8; ++i) {
    m.positions.emplace_back((i & 1) ? 1.0f : -1.0f, (i & 2) ? 1.0f : -1.0f, (i & 4) ? 1.0f : -1.0f);
  }
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  compute_normals(m);
  return m;
}

TEST(CpuCubeRenderer, GeometryLandsOnTheGlFaceAndTexel) {
  constexpr int kN = 64;
  const Mesh cube = unit_cube();
  struct Case {
    glm::vec3 where;
    int face;
    float s, t;
  };
  // Expected (face, s, t) from the GL table by hand: e.g. (10, -5, 0) has major axis +X,
  // sc = -rz = 0, tc = -ry = 5, so s = 0.5, t = (5 / 10 + 1) / 2 = 0.75.
  const Case cases[] = {
      {{10, -5, 0}, 0, 0.5f, 0.75f},  {{-10, 0, 5}, 1, 0.75f, 0.5f}, {{0, 10, -5}, 2, 0.5f, 0.25f},
      {{5, -10, 0}, 3, 0.75f, 0.5f},  {{5, 0, 10}, 4, 0.75f, 0.5f},  {{0, 5, -10}, 5, 0.5f, 0.25f},
  };
  CpuCubeRenderer renderer({.face_size = kN, .threads = 2});
  std::vector<std::uint8_t> rgba(renderer.output_bytes());
  for (const Case& c : cases) {
    ObjectInstance object;
    object.world_from_object = glm::translate(glm::mat4(1.0f), c.where);
    object.albedo = glm::vec3(1, 0, 0);
    CpuCubeScene scene{&cube, std::span<const ObjectInstance>(&object, 1), 100.0f, {}, glm::vec3(1.0f)};
    renderer.render(scene, glm::vec3(0.0f), rgba);
    const int col = static_cast<int>(c.s * kN);
    const int row = static_cast<int>(c.t * kN);
    EXPECT_EQ(texel(rgba, kN, c.face, col, row), (Rgb{255, 0, 0})) << "face " << c.face;
    // All red texels are on that face, around that texel (the cube spans about +-0.1 in
    // sc / ma, i.e. +-3.2 texels, plus its depth).
    int red = 0;
    for (int f = 0; f < 6; ++f) {
      for (int j = 0; j < kN; ++j) {
        for (int i = 0; i < kN; ++i) {
          if (texel(rgba, kN, f, i, j) != Rgb{255, 0, 0}) continue;
          ++red;
          EXPECT_EQ(f, c.face);
          EXPECT_LE(std::abs(i - col), 6) << "face " << f;
          EXPECT_LE(std::abs(j - row), 6) << "face " << f;
        }
      }
    }
    EXPECT_GE(red, 25) << "face " << c.face;
  }
}

// Everything a texel shows, checked against a ray cast along its direction: a floor-like
// triangle 1 unit below the centre crosses the near plane of four side faces and has
// vertices behind the camera of the +-X and +-Z faces.
TEST(CpuCubeRenderer, TriangleCrossingTheCameraIsClippedNotWrapped) {
  constexpr int kN = 48;
  Mesh tri;
  tri.name = "tri";
  tri.positions = {{-30, -1, -30}, {30, -1, -30}, {0, -1, 40}};
  tri.triangles = {{0, 1, 2}};
  compute_normals(tri);
  ObjectInstance object;
  object.albedo = glm::vec3(1, 0, 0);
  CpuCubeRenderer renderer({.face_size = kN, .threads = 2});
  std::vector<std::uint8_t> rgba(renderer.output_bytes());
  CpuCubeScene scene{&tri, std::span<const ObjectInstance>(&object, 1), 100.0f, {}, glm::vec3(1.0f)};
  renderer.render(scene, glm::vec3(0.0f), rgba);

  auto inside_2d = [](glm::vec2 p, glm::vec2 a, glm::vec2 b, glm::vec2 c) {
    auto e = [](glm::vec2 u, glm::vec2 v, glm::vec2 q) { return (v.x - u.x) * (q.y - u.y) - (v.y - u.y) * (q.x - u.x); };
    const float e0 = e(a, b, p), e1 = e(b, c, p), e2 = e(c, a, p);
    return (e0 >= 0 && e1 >= 0 && e2 >= 0) || (e0 <= 0 && e1 <= 0 && e2 <= 0);
  };
  const Rgb room = room_color_unlit();
  int mismatched = 0, red = 0;
  for (int f = 0; f < 6; ++f) {
    for (int j = 0; j < kN; ++j) {
      for (int i = 0; i < kN; ++i) {
        const glm::vec3 d = texel_direction(f, i, j, kN);
        bool hit = false;
        if (d.y < 0) {
          const glm::vec3 p = d * (-1.0f / d.y);  // on y = -1
          hit = inside_2d({p.x, p.z}, {-30, -30}, {30, -30}, {0, 40});
        }
        const Rgb got = texel(rgba, kN, f, i, j);
        ASSERT_TRUE(got == (Rgb{255, 0, 0}) || got == room) << f << " " << i << " " << j;
        red += got == (Rgb{255, 0, 0});
        mismatched += (got == (Rgb{255, 0, 0})) != hit;
      }
    }
  }
  // The -Y face (straight down) is covered wholly; the horizon splits the side faces.
  EXPECT_EQ(texel(rgba, kN, 3, kN / 2, kN / 2), (Rgb{255, 0, 0}));
  EXPECT_EQ(texel(rgba, kN, 2, kN / 2, kN / 2), room);
  EXPECT_GT(red, kN * kN);
  // Tolerance: only texel centres within the 1/256-texel vertex snap of an edge may differ.
  EXPECT_LE(mismatched, 6 * kN * kN / 500) << "of " << 6 * kN * kN << " texels";
}

TEST(CpuCubeRenderer, RoomWallsFillEveryFaceExactlyOnce) {
  constexpr int kN = 40;
  CpuCubeRenderer renderer({.face_size = kN, .threads = 3});
  std::vector<std::uint8_t> rgba(renderer.output_bytes());
  const Rgb room = room_color_unlit();
  for (const glm::vec3 centre : {glm::vec3(0.0f), glm::vec3(30, -20, 10), glm::vec3(-49, 49, 0)}) {
    CpuCubeScene scene{nullptr, {}, 100.0f, {}, glm::vec3(1.0f)};
    renderer.render(scene, centre, rgba);
    for (int f = 0; f < 6; ++f) {
      for (int j = 0; j < kN; ++j) {
        for (int i = 0; i < kN; ++i) ASSERT_EQ(texel(rgba, kN, f, i, j), room) << f << " " << i << " " << j;
      }
    }
    // The fill rule draws each texel once: no gaps, no double hits on shared edges.
    EXPECT_EQ(renderer.stats().fragments, 6 * kN * kN);
    EXPECT_GE(renderer.stats().triangles, 6 * 2);
  }
}

TEST(CpuCubeRenderer, PointLightFollowsTheGlAttenuation) {
  constexpr int kN = 64;
  CpuCubeRenderer renderer({.face_size = kN, .threads = 2});
  std::vector<std::uint8_t> rgba(renderer.output_bytes());
  PointLight light;
  light.position = glm::vec3(25, 0, 0);
  light.range = 35;
  const glm::vec3 ambient(0.1f);
  CpuCubeScene scene{nullptr, {}, 100.0f, std::span<const PointLight>(&light, 1), ambient};
  renderer.render(scene, glm::vec3(0.0f), rgba);
  // Per-pixel truth at the wall point a texel centre sees: albedo * (ambient + n.l *
  // attenuation), n = the wall's inward normal.
  auto expected_red = [&](int face, int col, int row) {
    const glm::vec3 d = texel_direction(face, col, row, kN);
    const float major = std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
    const glm::vec3 p = d * (50.0f / major);
    const glm::vec3 normal = face == 0 ? glm::vec3(-1, 0, 0) : glm::vec3(1, 0, 0);
    const glm::vec3 to_light = light.position - p;
    const float dist = glm::length(to_light);
    const float ndl = std::max(0.0f, glm::dot(normal, to_light / dist));
    const float q = dist / light.range;
    return CpuCubeRenderer::kRoomAlbedo.r * (ambient.r + ndl / (1 + q * q)) * 255.0f;
  };
  // Tolerance 3 levels: lighting is per vertex (Gouraud over the walls' 16 x 16 grid of
  // 6.25-unit cells), which flattens the peak under a light; 25 units from the +X wall the
  // error stays under 3 levels (10 units away it reaches 6).
  for (const auto& [col, row] : {std::pair{kN / 2, kN / 2}, std::pair{kN / 4, kN / 2}, std::pair{10, 50}}) {
    EXPECT_NEAR(texel(rgba, kN, 0, col, row)[0], expected_red(0, col, row), 3.0) << col << " " << row;
    // The -X wall, about 75 units from the light.
    EXPECT_NEAR(texel(rgba, kN, 1, col, row)[0], expected_red(1, col, row), 2.0) << col << " " << row;
  }
}

TEST(CpuCubeRenderer, BytesAreIdenticalForOneTwoAndThreeThreads) {
  Mesh mesh = load_mesh("battleship");
  fit_mesh_to_room(mesh, 100.0f);
  std::vector<ObjectInstance> objects;
  for (int k = 0; k < 7; ++k) {
    ObjectInstance o;
    const float a = static_cast<float>(k) * 0.9f;
    o.world_from_object = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(20 * std::cos(a), 5.0f * static_cast<float>(k % 3) - 5, 20 * std::sin(a))),
                                      a, glm::vec3(0, 1, 0));
    o.albedo = glm::vec3(0.3f + 0.1f * static_cast<float>(k % 5), 0.6f, 0.9f - 0.1f * static_cast<float>(k % 4));
    objects.push_back(o);
  }
  std::vector<PointLight> lights(3);
  lights[0].position = {10, 30, 0};
  lights[1].position = {-20, 10, 25};
  lights[1].color = {1.0f, 0.8f, 0.6f};
  lights[2].position = {0, -30, -30};
  const CpuCubeScene scene{&mesh, objects, 100.0f, lights, glm::vec3(0.1f)};
  std::vector<std::vector<std::uint8_t>> out;
  std::vector<CpuCubeStats> stats;
  for (int threads : {1, 2, 3}) {
    CpuCubeRenderer renderer({.face_size = 56, .threads = threads});
    out.emplace_back(renderer.output_bytes());
    renderer.render(scene, glm::vec3(2, 1, -3), out.back());
    renderer.render(scene, glm::vec3(2, 1, -3), out.back());  // second frame: same bytes
    stats.push_back(renderer.stats());
  }
  EXPECT_EQ(out[0], out[1]);
  EXPECT_EQ(out[0], out[2]);
  for (const CpuCubeStats& s : stats) {
    EXPECT_EQ(s.triangles, stats[0].triangles);
    EXPECT_EQ(s.fragments, stats[0].fragments);
  }
  // Some objects are seen (not only the room): more triangles than the room's.
  const int room_triangles = 6 * 2 * CpuCubeRenderer::kRoomWallSubdivisions * CpuCubeRenderer::kRoomWallSubdivisions;
  EXPECT_GT(stats[0].triangles, room_triangles + 7 * 9664 / 2);
  EXPECT_GT(stats[0].fragments, 6 * 56 * 56);
}

TEST(CpuCubeRenderer, BadSettingsAndBuffersAreRejected) {
  EXPECT_THROW(CpuCubeRenderer({.face_size = 0, .threads = 1}), std::invalid_argument);
  EXPECT_THROW(CpuCubeRenderer({.face_size = 16, .threads = 0}), std::invalid_argument);
  try {
    CpuCubeSettings{.face_size = 5000, .threads = 1}.validate();
    FAIL() << "expected invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("face_size"), std::string::npos) << e.what();
  }
  CpuCubeRenderer renderer({.face_size = 8, .threads = 1});
  std::vector<std::uint8_t> small(10);
  EXPECT_THROW(renderer.render(CpuCubeScene{}, glm::vec3(0.0f), small), std::invalid_argument);
  std::vector<std::uint8_t> ok(renderer.output_bytes());
  ObjectInstance o;
  CpuCubeScene no_mesh;
  no_mesh.objects = std::span<const ObjectInstance>(&o, 1);
  EXPECT_THROW(renderer.render(no_mesh, glm::vec3(0.0f), ok), std::invalid_argument);
  CpuCubeScene no_room;
  no_room.room_size = 0;
  EXPECT_THROW(renderer.render(no_room, glm::vec3(0.0f), ok), std::invalid_argument);
}

}  // namespace
}  // namespace frameplan::render
