#include "frameplan/scene/features.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "frameplan/scene/scene_json.h"

namespace frameplan::scene {
namespace {

const std::string kScenes = std::string(FRAMEPLAN_SOURCE_DIR) + "/data/scenes/";

TEST(Features, ThesisReferenceRoom) {
  // CLAIMS.md: 1920x1080, battleship (9664 faces), one light.
  const Features f = features(load_scene_file(kScenes + "reference_room.json"));
  EXPECT_EQ(f.pixels, 1920 * 1080);
  EXPECT_EQ(f.polygons_per_object, 9664);
  EXPECT_EQ(f.lights, 1);
  EXPECT_DOUBLE_EQ(f.budget_ms, 1000.0 / 60.0);
}

TEST(Features, EverySubsystemSceneActivatesAllSeven) {
  const Features f = features(load_scene_file(kScenes + "every_subsystem.json"));
  ASSERT_EQ(f.active.size(), kAllSubsystems.size());
  for (std::size_t i = 0; i < kAllSubsystems.size(); ++i) {
    EXPECT_EQ(f.active[i].subsystem, kAllSubsystems[i]);  // catalog order
  }
}

TEST(Features, SubsystemsNotCalledForAreAbsent) {
  const SceneSpec spec = parse_scene(R"({"effects": {"shading": "high"}})", "t.json");
  const Features f = features(spec);
  ASSERT_EQ(f.active.size(), 1u);
  EXPECT_EQ(f.active[0].subsystem, Subsystem::kShading);
  EXPECT_FALSE(spec.calls_for(Subsystem::kShadows));
}

TEST(Features, FactsUseKnowledgeBaseNames) {
  const SceneSpec spec = parse_scene(
      R"({"lights": {"static": 2, "dynamic": 3}, "objects": 4, "mesh": "tiger",
          "particles": 1500, "caster_distance": 12.5, "resolution": [640, 480]})",
      "t.json");
  const auto facts = features(spec).facts();
  EXPECT_EQ(facts.at("lights"), 5);
  EXPECT_EQ(facts.at("static_lights"), 2);
  EXPECT_EQ(facts.at("dynamic_lights"), 3);
  EXPECT_EQ(facts.at("light_nature"), 1);
  EXPECT_EQ(facts.at("caster_distance"), 12.5);
  EXPECT_EQ(facts.at("objects"), 4);
  EXPECT_EQ(facts.at("polygons"), 4 * 599);
  EXPECT_EQ(facts.at("particle_count"), 1500);
  EXPECT_EQ(facts.count("particles"), 0u);
  EXPECT_EQ(facts.at("pixels"), 640 * 480);
}

TEST(Features, StaticOnlyLightingHasNatureZero) {
  const auto facts =
      features(parse_scene(R"({"lights": {"static": 4, "dynamic": 0}})", "t.json")).facts();
  EXPECT_EQ(facts.at("light_nature"), 0);
}

class ObjFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("frameplan_obj_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const auto path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  std::filesystem::path dir_;
};

TEST_F(ObjFile, TrianglesAndQuadsAreCounted) {
  const std::string obj = write("m.obj",
                                "# a quad and a triangle\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                "f 1 2 3 4\nf 1/1/1 2/2/2 3/3/3\n");
  EXPECT_EQ(count_obj_triangles(obj), 3);
}

TEST_F(ObjFile, MeshPathIsResolvedAgainstTheSpecFolder) {
  write("m.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n");
  const std::string spec_path = write("s.json", R"({"mesh": "m.obj", "objects": 2})");
  const Features f = features(load_scene_file(spec_path));
  EXPECT_EQ(f.polygons_per_object, 1);
  EXPECT_EQ(f.polygons, 2);
}

TEST_F(ObjFile, FaceWithTwoVerticesNamesTheLine) {
  const std::string obj = write("bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n");
  try {
    count_obj_triangles(obj);
    FAIL() << "expected SpecError";
  } catch (const SpecError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace frameplan::scene
