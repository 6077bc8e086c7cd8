#include "frameplan/scene/scene_json.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace frameplan::scene {
namespace {

// Parses `text` expecting a SpecError; returns it for the caller to inspect.
SpecError rejection(const std::string& text) {
  try {
    parse_scene(text, "spec.json");
  } catch (const SpecError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted: " << text;
  return SpecError("", "", "");
}

void expect_rejected(const std::string& text, const std::string& path,
                     const std::string& expected_fragment) {
  const SpecError e = rejection(text);
  EXPECT_EQ(e.source(), "spec.json");
  EXPECT_EQ(e.json_path(), path) << e.what();
  EXPECT_NE(e.expected().find(expected_fragment), std::string::npos)
      << "message: " << e.what() << "\nshould contain: " << expected_fragment;
  // The message a user sees names the file and the path.
  EXPECT_EQ(std::string(e.what()).rfind("spec.json: " + (path.empty() ? "" : path + ": "), 0), 0u)
      << e.what();
}

TEST(SceneJson, EmptyObjectGivesDefaults) {
  const SceneSpec spec = parse_scene("{}", "spec.json");
  EXPECT_EQ(spec, SceneSpec{});
  EXPECT_TRUE(spec.effects.empty());
}

TEST(SceneJson, DesignExampleReads) {
  // The example in docs/design.md, verbatim.
  const SceneSpec spec = parse_scene(R"({
    "resolution": [1920, 1080], "seed": 1, "mesh": "battleship", "objects": 25,
    "lights": { "static": 0, "dynamic": 8 }, "caster_distance": 20, "particles": 1500,
    "budget_fps": 60,
    "effects": { "shadows": "auto", "shading": "high", "physics": "cpu.very_high" } })",
                                     "spec.json");
  EXPECT_EQ(spec.objects, 25);
  EXPECT_EQ(spec.dynamic_lights, 8);
  EXPECT_EQ(spec.particles, 1500);
  ASSERT_EQ(spec.effects.size(), 3u);
  EXPECT_TRUE(spec.effects.at(Subsystem::kShadows).automatic);
  EXPECT_EQ(spec.effects.at(Subsystem::kShading).variant, "high");
  EXPECT_EQ(spec.effects.at(Subsystem::kPhysics).variant, "cpu.very_high");
}

TEST(SceneJson, RoundTripKeepsEveryField) {
  SceneSpec spec;
  spec.width = 800;
  spec.height = 600;
  spec.seed = 12345678901234ull;
  spec.mesh = "tiger";
  spec.objects = 125;
  spec.static_lights = 3;
  spec.dynamic_lights = 13;
  spec.caster_distance = 0.1 + 0.2;  // not exactly representable in short decimal
  spec.particles = 9000;
  spec.budget_fps = 29.97;
  spec.room_size = 250;
  spec.effects[Subsystem::kShadows] = {true, ""};
  spec.effects[Subsystem::kReflection] = {false, "medium"};
  spec.effects[Subsystem::kParticles] = {false, "gpu.high"};
  spec.camera = CameraSpec{{1, 2, 3}, {0, 0, 0}, 75};
  spec.mesh_position = Vec3{-4.5, 0, 10};
  spec.light_positions = {{1, 1, 1}, {-2, 3, 40}};
  spec.shadow_map_size = 2048;
  const SceneSpec back = parse_scene(to_json_text(spec), "written.json");
  EXPECT_EQ(back, spec);
  EXPECT_EQ(to_json_text(back), to_json_text(spec));
}

TEST(SceneJson, RoundTripOfDefaults) {
  EXPECT_EQ(parse_scene(to_json_text(SceneSpec{}), "w.json"), SceneSpec{});
}

TEST(SceneJson, ShippedScenesAreValid) {
  const std::filesystem::path dir = std::filesystem::path(FRAMEPLAN_SOURCE_DIR) / "data/scenes";
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    EXPECT_NO_THROW(load_scene_file(entry.path().string())) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 2);
}

// One test per rejection.
TEST(SceneJsonRejects, MalformedJsonWithLineAndColumn) {
  const SpecError e = rejection("{\n  \"objects\": 3,\n  \"mesh\": tiger\n}");
  EXPECT_EQ(e.json_path(), "");
  EXPECT_NE(e.expected().find("line 3"), std::string::npos) << e.what();
}
TEST(SceneJsonRejects, TopLevelNotAnObject) { expect_rejected("[1, 2]", "", "expected an object"); }
TEST(SceneJsonRejects, UnknownKey) { expect_rejected(R"({"lightz": 3})", "lightz", "unknown key"); }
TEST(SceneJsonRejects, UnknownNestedKey) {
  expect_rejected(R"({"lights": {"moving": 3}})", "lights.moving", "unknown key");
}
TEST(SceneJsonRejects, DuplicateKey) {
  expect_rejected(R"({"objects": 3, "objects": 4})", "objects", "duplicate key");
}
TEST(SceneJsonRejects, WrongType) {
  expect_rejected(R"({"objects": "many"})", "objects", "whole number");
}
TEST(SceneJsonRejects, FractionalCount) {
  expect_rejected(R"({"particles": 1.5})", "particles", "whole number");
}
TEST(SceneJsonRejects, NegativeDynamicLights) {
  expect_rejected(R"({"lights": {"dynamic": -1}})", "lights.dynamic", "cannot be negative");
}
TEST(SceneJsonRejects, NegativeObjects) {
  expect_rejected(R"({"objects": -2})", "objects", "cannot be negative");
}
TEST(SceneJsonRejects, TooManyLightsInAll) {
  expect_rejected(R"({"lights": {"static": 1000, "dynamic": 1000}})", "lights", "at most");
}
TEST(SceneJsonRejects, InfiniteNumber) {
  // JSON has no NaN literal; an overflowing literal is the way a non-finite value arrives.
  // nlohmann reports it while parsing, before the path is known: the message names the
  // literal instead.
  const SpecError e = rejection(R"({"caster_distance": 1e999})");
  EXPECT_NE(e.expected().find("finite"), std::string::npos) << e.what();
  EXPECT_NE(e.expected().find("1e999"), std::string::npos) << e.what();
}
TEST(SceneJsonRejects, NullNumber) {
  expect_rejected(R"({"budget_fps": null})", "budget_fps", "expected a number");
}
TEST(SceneJsonRejects, ZeroResolution) {
  expect_rejected(R"({"resolution": [0, 1080]})", "resolution[0]", "[1, 16384]");
}
TEST(SceneJsonRejects, ResolutionAbove16384) {
  expect_rejected(R"({"resolution": [1920, 16385]})", "resolution[1]", "[1, 16384]");
}
TEST(SceneJsonRejects, ResolutionOfOneNumber) {
  expect_rejected(R"({"resolution": [1920]})", "resolution", "[width, height]");
}
TEST(SceneJsonRejects, UnknownMesh) {
  expect_rejected(R"({"mesh": "teapot"})", "mesh", "unknown mesh");
}
TEST(SceneJsonRejects, MissingObjFile) {
  expect_rejected(R"({"mesh": "/nonexistent/teapot.obj"})", "mesh", "does not exist");
}
TEST(SceneJsonRejects, UnknownSubsystem) {
  expect_rejected(R"({"effects": {"fog": "auto"}})", "effects.fog", "unknown subsystem");
}
TEST(SceneJsonRejects, UnknownVariant) {
  expect_rejected(R"({"effects": {"shadows": "ray_traced"}})", "effects.shadows",
                  "unknown variant");
}
TEST(SceneJsonRejects, PhysicsWithoutDevice) {
  expect_rejected(R"({"effects": {"physics": "very_high"}})", "effects.physics", "cpu.very_high");
}
TEST(SceneJsonRejects, VariantNotAString) {
  expect_rejected(R"({"effects": {"post": 2}})", "effects.post", "expected a string");
}
TEST(SceneJsonRejects, CasterDistanceAbove90InDefaultRoom) {
  expect_rejected(R"({"caster_distance": 90.5})", "caster_distance", "[0, 90]");
}
TEST(SceneJsonRejects, NegativeCasterDistance) {
  expect_rejected(R"({"caster_distance": -1})", "caster_distance", "[0, 90]");
}
TEST(SceneJsonRejects, ZeroBudget) {
  expect_rejected(R"({"budget_fps": 0})", "budget_fps", "(0, 10000]");
}
TEST(SceneJsonRejects, CameraOutsideRoom) {
  expect_rejected(R"({"camera": {"position": [0, 0, 51], "target": [0, 0, 0]}})",
                  "camera.position[2]", "inside the room");
}
TEST(SceneJsonRejects, CameraLookingAtItself) {
  expect_rejected(R"({"camera": {"position": [1, 1, 1], "target": [1, 1, 1]}})", "camera.target",
                  "different");
}
TEST(SceneJsonRejects, CameraFieldOfView) {
  expect_rejected(R"({"camera": {"position": [1, 1, 1], "target": [0, 0, 0], "fov_deg": 180}})",
                  "camera.fov_deg", "(0, 180)");
}
TEST(SceneJsonRejects, MoreLightPositionsThanLights) {
  expect_rejected(R"({"lights": {"dynamic": 1, "positions": [[0, 0, 0], [1, 1, 1]]}})",
                  "lights.positions", "at most one position per light");
}
TEST(SceneJsonRejects, LightPositionNotAVector) {
  expect_rejected(R"({"lights": {"dynamic": 1, "positions": [[0, 0]]}})", "lights.positions[0]",
                  "3 numbers");
}
TEST(SceneJsonRejects, ShadowMapSizeOutsideEveryAlgorithmsRange) {
  expect_rejected(R"({"shadow_map_size": 8})", "shadow_map_size", "[16, 4096]");
  expect_rejected(R"({"shadow_map_size": 8192})", "shadow_map_size", "[16, 4096]");
  expect_rejected(R"({"shadow_map_size": 512.5})", "shadow_map_size", "whole number");
}
TEST(SceneJson, ShadowMapSizeIsUnsetUnlessGiven) {
  EXPECT_FALSE(parse_scene("{}", "s.json").shadow_map_size.has_value());
  EXPECT_EQ(to_json_text(SceneSpec{}).find("shadow_map_size"), std::string::npos);
  EXPECT_EQ(parse_scene(R"({"shadow_map_size": 16})", "s.json").shadow_map_size, 16);
}
TEST(SceneJsonRejects, RoomSizeZero) {
  expect_rejected(R"({"room_size": 0})", "room_size", "[1, 1000000]");
}

TEST(SceneJson, LargerRoomAllowsFartherCasters) {
  // docs/design.md: caster distance in [0, 90] unless the room is larger.
  const SceneSpec spec = parse_scene(R"({"room_size": 400, "caster_distance": 300})", "s.json");
  EXPECT_EQ(spec.caster_distance, 300);
  EXPECT_DOUBLE_EQ(spec.max_caster_distance(), 360);
  expect_rejected(R"({"room_size": 400, "caster_distance": 361})", "caster_distance", "360");
}

TEST(SceneJson, BoundaryValuesAreAccepted) {
  EXPECT_NO_THROW(parse_scene(
      R"({"resolution": [16384, 1], "caster_distance": 90, "objects": 0,
          "lights": {"static": 0, "dynamic": 0}, "particles": 0})",
      "s.json"));
  EXPECT_NO_THROW(parse_scene(R"({"caster_distance": 0})", "s.json"));
}

TEST(SceneJson, MissingFileIsASpecError) {
  EXPECT_THROW(load_scene_file("/nonexistent/scene.json"), SpecError);
}

}  // namespace
}  // namespace frameplan::scene
