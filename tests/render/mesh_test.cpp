// Built-in meshes have the thesis's face counts exactly (docs/design.md decision 4), closed or
// open as stated; OBJ loading triangulates and reports bad input with file and line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <glm/geometric.hpp>

#include "frameplan/render/edge_adjacency.h"
#include "frameplan/render/mesh.h"
#include "frameplan/scene/features.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::render {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/frameplan_render_" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(BuiltinMesh, FaceCountsAreTheThesisOnesExactly) {
  for (const scene::BuiltinMesh& b : scene::kBuiltinMeshes) {
    const Mesh m = make_builtin_mesh(b.name);
    EXPECT_EQ(m.triangle_count(), b.faces) << b.name;
    EXPECT_EQ(m.normals.size(), m.positions.size()) << b.name;
    for (const glm::vec3& p : m.positions) {
      ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) << b.name;
    }
  }
}

TEST(BuiltinMesh, CarShapesBattleshipAreClosedOrientedManifolds) {
  for (const char* name : {"car", "shapes", "battleship"}) {
    const Mesh m = make_builtin_mesh(name);
    const EdgeAdjacency a = build_edge_adjacency(m);
    EXPECT_TRUE(a.closed()) << name << ": " << a.boundary_edges << " boundary edges, "
                            << a.non_manifold_edges << " non-manifold";
    EXPECT_EQ(a.misoriented_edges, 0) << name;
    EXPECT_EQ(a.degenerate_faces, 0) << name;
    // Closed triangle mesh: every edge has two faces, so E = 3F / 2.
    EXPECT_EQ(static_cast<std::int64_t>(a.edges.size()) * 2, m.triangle_count() * 3) << name;
    for (const Edge& e : a.edges) {
      ASSERT_NE(e.face1, EdgeAdjacency::kNoFace) << name;
      ASSERT_NE(e.face0, e.face1) << name;
    }
  }
}

TEST(BuiltinMesh, TigerIsOpenButOriented) {
  const Mesh m = make_builtin_mesh("tiger");
  const EdgeAdjacency a = build_edge_adjacency(m);
  EXPECT_FALSE(a.closed());
  EXPECT_GT(a.boundary_edges, 0);
  EXPECT_EQ(a.non_manifold_edges, 0);
  EXPECT_EQ(a.misoriented_edges, 0);
}

TEST(BuiltinMesh, FaceNormalsPointOutward) {
  // For the closed meshes the enclosed volume (divergence theorem) is positive.
  for (const char* name : {"car", "shapes", "battleship"}) {
    const Mesh m = make_builtin_mesh(name);
    double volume = 0;
    for (const auto& t : m.triangles) {
      volume += glm::dot(m.positions[t[0]], glm::cross(m.positions[t[1]], m.positions[t[2]]));
    }
    EXPECT_GT(volume, 0.0) << name;
  }
}

TEST(BuiltinMesh, SameEveryTime) {
  const Mesh a = make_builtin_mesh("battleship");
  const Mesh b = make_builtin_mesh("battleship");
  ASSERT_EQ(a.positions.size(), b.positions.size());
  for (std::size_t i = 0; i < a.positions.size(); ++i) ASSERT_EQ(a.positions[i], b.positions[i]);
}

TEST(BuiltinMesh, UnknownNameThrows) {
  EXPECT_THROW(make_builtin_mesh("teapot"), std::invalid_argument);
}

TEST(ObjLoader, ReadsAndTriangulatesPolygons) {
  // A cube of six quads (12 triangles), with vt/vn forms, a comment, a group, a
  // relative index and a trailing w.
  const std::string path = write_temp("cube.obj", R"(# a cube
o cube
v -1 -1 -1
v 1 -1 -1
v 1 1 -1
v -1 1 -1
v -1 -1 1
v 1 -1 1
v 1 1 1
v -1 1 1 1.0
vt 0 0
vn 0 0 1
g sides
f 1 4 3 2
f 5 6 7 8
f 1/1 2/1 6/1 5/1
f 2//1 3//1 7//1 6//1
f 3/1/1 4/1/1 8/1/1 7/1/1
f -4 -1 -5 -8
)");
  const Mesh m = load_obj(path);
  EXPECT_EQ(m.positions.size(), 8u);
  EXPECT_EQ(m.triangle_count(), 12);
  EXPECT_EQ(m.triangle_count(), scene::count_obj_triangles(path));  // agrees with features
  const EdgeAdjacency a = build_edge_adjacency(m);
  EXPECT_TRUE(a.closed_and_oriented());
  for (const glm::vec3& n : m.normals) EXPECT_NEAR(glm::length(n), 1.0f, 1e-5f);
}

void expect_obj_error(const std::string& name, const std::string& text, int line,
                      const std::string& fragment) {
  const std::string path = write_temp(name, text);
  try {
    load_obj(path);
    ADD_FAILURE() << name << " should not load";
  } catch (const ObjError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.file(), path);
    const std::string what = e.what();
    EXPECT_NE(what.find(path + ":" + std::to_string(line) + ":"), std::string::npos) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
}

TEST(ObjLoader, BadInputNamesFileAndLine) {
  expect_obj_error("bad_vertex.obj", "v 0 0 0\nv 1 0 zero\nf 1 2 1\n", 2, "three finite numbers");
  expect_obj_error("short_face.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2\n", 5,
                   "at least three vertices");
  expect_obj_error("past_end.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", 4,
                   "past the last vertex");
  expect_obj_error("zero_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4, "non-zero");
  expect_obj_error("relative.obj", "v 0 0 0\nf -1 -2 -3\n", 2, "before the first vertex");
  expect_obj_error("keyword.obj", "v 0 0 0\nbogus 1 2\n", 2, "got 'bogus'");
  expect_obj_error("no_faces.obj", "v 0 0 0\n", 0, "at least one face");
  expect_obj_error("nan.obj", "v nan 0 0\n", 1, "finite");
  try {
    load_obj("/nonexistent/frameplan.obj");
    ADD_FAILURE();
  } catch (const ObjError& e) {
    EXPECT_EQ(e.line(), 0);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(ObjLoader, DegenerateTrianglesAreKeptAndHarmless) {
  // Two good triangles, one with zero area (collinear), one with a repeated index.
  const std::string path = write_temp("degenerate.obj",
                                      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\n"
                                      "f 1 2 3\nf 1 2 4\nf 2 2 3\nf 3 2 4\n");
  const Mesh m = load_obj(path);
  EXPECT_EQ(m.triangle_count(), 4);
  for (const glm::vec3& n : m.normals) {
    EXPECT_TRUE(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z));
    EXPECT_NEAR(glm::length(n), 1.0f, 1e-5f);
  }
  const EdgeAdjacency a = build_edge_adjacency(m);
  EXPECT_EQ(a.degenerate_faces, 1);
  EXPECT_FALSE(a.closed());
}

TEST(EdgeAdjacency, NonManifoldEdgeIsSplitAndCounted) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  m.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};  // edge 0-1 in three faces
  const EdgeAdjacency a = build_edge_adjacency(m);
  EXPECT_EQ(a.non_manifold_edges, 1);
  EXPECT_FALSE(a.closed());
  for (const Edge& e : a.edges) {
    EXPECT_NE(e.face0, EdgeAdjacency::kNoFace);
  }
}

TEST(EdgeAdjacency, Face0RunsV0ToV1) {
  const Mesh m = make_builtin_mesh("car");
  const EdgeAdjacency a = build_edge_adjacency(m);
  for (const Edge& e : a.edges) {
    const auto& t = m.triangles[e.face0];
    bool found = false;
    for (int k = 0; k < 3; ++k) found |= t[k] == e.v0 && t[(k + 1) % 3] == e.v1;
    ASSERT_TRUE(found);
  }
}

}  // namespace
}  // namespace frameplan::render
