#include "frameplan/measure/sweep.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "frameplan/scene/scene_json.h"

namespace frameplan::measure {
namespace {

class SweepTest : public ::testing::Test {
 protected:
  std::string write(const std::string& text) {
    path_ = (std::filesystem::temp_directory_path() /
             ("frameplan_sweep_" + std::to_string(::getpid()) + ".json"))
                .string();
    std::ofstream(path_) << text;
    return path_;
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::string path_;
};

constexpr const char* kSweep = R"({
  "name": "t",
  "base": {"caster_distance": 30, "budget_fps": 30},
  "axes": {
    "variant": ["frame.base", "shadows.shadow_map", "shadows.octree_sse"],
    "lights": [1, 2, 4],
    "light_kind": ["dynamic", "static"],
    "mesh": ["car", "tiger"],
    "resolution": [[320, 180]]
  },
  "exclude": [{"variant": "shadows.octree_sse", "light_kind": "dynamic"}],
  "repetition": {"min_frames": 10, "max_frames": 50},
  "quick": {"axes": {"lights": [1], "mesh": ["car"]}, "repetition": {"max_frames": 12}}
})";

TEST_F(SweepTest, ExpandsTheProductMinusExclusions) {
  const Sweep s = load_sweep(write(kSweep));
  // 3 variants x 3 lights x 2 kinds x 2 meshes = 36, less octree with dynamic (3 x 2) = 30.
  ASSERT_EQ(s.configurations.size(), 30u);
  std::set<std::string> keys;
  for (const SweepConfig& c : s.configurations) {
    EXPECT_TRUE(keys.insert(c.key).second) << "duplicate key " << c.key;
    EXPECT_EQ(c.spec.caster_distance, 30);
    EXPECT_EQ(c.spec.width, 320);
    if (c.variant == "frame.base") {
      EXPECT_TRUE(c.spec.effects.empty());
    } else {
      EXPECT_EQ(c.subsystem, "shadows");
      EXPECT_TRUE(c.spec.calls_for(scene::Subsystem::kShadows));
    }
    if (c.variant == "shadows.octree_sse") {
      EXPECT_EQ(c.spec.dynamic_lights, 0);
    }
  }
  EXPECT_EQ(s.repetition.min_frames, 10);
  EXPECT_EQ(s.repetition.max_frames, 50);
}

TEST_F(SweepTest, ExpansionOrderIsStable) {
  const Sweep a = load_sweep(write(kSweep));
  const Sweep b = load_sweep(path_);
  ASSERT_EQ(a.configurations.size(), b.configurations.size());
  for (std::size_t i = 0; i < a.configurations.size(); ++i) {
    EXPECT_EQ(a.configurations[i].key, b.configurations[i].key);
    EXPECT_EQ(a.configurations[i].index, static_cast<int>(i));
  }
}

TEST_F(SweepTest, QuickOverridesAxesAndRepetition) {
  const Sweep s = load_sweep(write(kSweep), /*quick=*/true);
  // 3 variants x 1 light x 2 kinds x 1 mesh, less octree dynamic = 5.
  EXPECT_EQ(s.configurations.size(), 5u);
  EXPECT_EQ(s.repetition.max_frames, 12);
}

TEST_F(SweepTest, ShardsAreDisjointAndComplete) {
  const Sweep s = load_sweep(write(kSweep));
  std::multiset<std::string> seen;
  for (int i = 0; i < 4; ++i) {
    for (const SweepConfig& c : shard_of(s.configurations, {i, 4})) seen.insert(c.key);
  }
  EXPECT_EQ(seen.size(), s.configurations.size());
  for (const SweepConfig& c : s.configurations) EXPECT_EQ(seen.count(c.key), 1u);
  EXPECT_THROW(parse_shard("4/4"), std::invalid_argument);
  EXPECT_THROW(parse_shard("1"), std::invalid_argument);
  EXPECT_THROW(parse_shard("-1/2"), std::invalid_argument);
  EXPECT_EQ(parse_shard("2/5").index, 2);
}

void expect_error(const std::string& path, const std::string& text, const std::string& json_path,
                  const std::string& fragment) {
  std::ofstream(path) << text;
  try {
    load_sweep(path);
    FAIL() << "accepted " << text;
  } catch (const scene::SpecError& e) {
    EXPECT_EQ(e.json_path(), json_path) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST_F(SweepTest, BadFilesNameThePath) {
  const std::string p = write("{}");
  expect_error(p, R"({"axes": {}})", "name", "non-empty string");
  expect_error(p, R"({"name": "x", "axes": {"colour": [1]}})", "axes.colour", "unknown axis");
  expect_error(p, R"({"name": "x", "axes": {"variant": ["shadows.raytraced"]}})", "axes.variant[0]",
               "unknown variant");
  expect_error(p, R"({"name": "x", "axes": {"lights": [1, -2]}})", "axes.lights[1]",
               "whole number");
  expect_error(p, R"({"name": "x", "axes": {"mesh": ["teapot"]}})", "axes.mesh[0]",
               "built-in mesh");
  expect_error(p, R"({"name": "x", "base": {"lights": {"dynamic": -1}}})", "base.lights.dynamic",
               "negative");
  expect_error(p, R"({"name": "x", "repetition": {"min_frames": 10, "max_frames": 5}})",
               "repetition", "max_frames");
  expect_error(p, R"({"name": "x", "repetition": {"instances": 0}})", "repetition.instances",
               "whole number");
  expect_error(p, R"({"name": "x", "repetition": {"instances": 17}})", "repetition.instances",
               "whole number");
  expect_error(p, R"({"name": "x", "axes": {"lights": []}})", "axes.lights", "non-empty");
  expect_error(p, R"({"name": "x", "extra": 1})", "extra", "unknown key");
  expect_error(p, R"({"name": "x", "axes": {"shadow_map_size": [512, 8]}})", "axes.shadow_map_size[1]",
               "[16, 4096]");
  expect_error(p, R"({"name": "x", "base": {"shadow_map_size": 512}})", "base.shadow_map_size",
               "axes.shadow_map_size");
  expect_error(p, R"({"name": "x", "accuracy": "yes"})", "accuracy", "true or false");
}

TEST_F(SweepTest, MapSizeAxisSizesEachConfigurationAndJoinsOnlyItsKeys) {
  const Sweep s = load_sweep(write(R"({
    "name": "m",
    "axes": {"variant": ["shadows.shadow_map", "shadows.thakur"], "lights": [1, 2],
             "shadow_map_size": [64, 2048]},
    "exclude": [{"variant": "shadows.thakur", "shadow_map_size": 2048}],
    "accuracy": true
  })"));
  EXPECT_TRUE(s.accuracy);
  // 2 variants x 2 lights x 2 sizes, less thakur at 2048 (2).
  ASSERT_EQ(s.configurations.size(), 6u);
  std::set<std::string> keys;
  for (const SweepConfig& c : s.configurations) {
    EXPECT_TRUE(keys.insert(c.key).second) << c.key;
    ASSERT_TRUE(c.spec.shadow_map_size.has_value()) << c.key;
    EXPECT_NE(c.key.find(";shadow_map_size=" + std::to_string(*c.spec.shadow_map_size)), std::string::npos)
        << c.key;
    EXPECT_EQ(c.map_size_path, *c.spec.shadow_map_size == 64 ? "axes.shadow_map_size[0]"
                                                             : "axes.shadow_map_size[1]");
    EXPECT_FALSE(c.variant == "shadows.thakur" && *c.spec.shadow_map_size == 2048);
  }
  // Without the axis nothing is sized and the keys are those sweeps always had.
  const Sweep plain = load_sweep(write(kSweep));
  EXPECT_FALSE(plain.accuracy);
  for (const SweepConfig& c : plain.configurations) {
    EXPECT_FALSE(c.spec.shadow_map_size.has_value());
    EXPECT_TRUE(c.map_size_path.empty());
    EXPECT_EQ(c.key.find("shadow_map_size"), std::string::npos);
  }
  EXPECT_EQ(plain.configurations[0].key,
            "sweep=t;variant=frame.base;lights=1;light_kind=dynamic;mesh=car;resolution=320x180;"
            "objects=1;particles=0");
}

TEST_F(SweepTest, ShippedSweepsLoad) {
  const std::filesystem::path dir = std::filesystem::path(FRAMEPLAN_SOURCE_DIR) / "data/sweeps";
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    EXPECT_NO_THROW(load_sweep(entry.path().string())) << entry.path();
    EXPECT_NO_THROW(load_sweep(entry.path().string(), true)) << entry.path();
    ++n;
  }
  EXPECT_GE(n, 1);
}

}  // namespace
}  // namespace frameplan::measure
