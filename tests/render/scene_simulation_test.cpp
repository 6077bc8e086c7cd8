// `run` simulates what the spec names (render/scene_simulation.h): physics bodies stepped
// and drawn, particles updated and drawn, each with its time and work in the summary; a
// subsystem the spec does not name costs nothing and changes nothing.
#include "frameplan/render/scene_simulation.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include "frameplan/render/run.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::render {
namespace {

scene::SceneSpec small(const std::string& effects) {
  return scene::parse_scene(R"({"resolution": [160, 90], "mesh": "car", "objects": 8, "particles": 2000,
      "lights": {"static": 0, "dynamic": 1}, "budget_fps": 30, "effects": )" + effects + "}",
                            "small.json");
}

RunSummary run(const scene::SceneSpec& spec, bool simulate) {
  RunOptions o;
  o.frames = 4;
  o.warmup = 2;
  o.check_errors = true;
  if (simulate) o.simulation = make_scene_simulation;
  return run_scene(spec, o);
}

// The share of pixels that differ by more than a few levels in any channel.
double changed_share(const Image& a, const Image& b) {
  EXPECT_EQ(a.rgba.size(), b.rgba.size());
  std::size_t changed = 0;
  for (std::size_t i = 0; i + 3 < a.rgba.size() && i + 3 < b.rgba.size(); i += 4) {
    for (int c = 0; c < 3; ++c) {
      if (std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c])) > 8) {
        ++changed;
        break;
      }
    }
  }
  return static_cast<double>(changed) / static_cast<double>(a.rgba.size() / 4);
}

class PhysicsInRun : public ::testing::TestWithParam<const char*> {};

TEST_P(PhysicsInRun, StepsTheBodiesAndDrawsTheObjectsWhereTheyAre) {
  const std::string variant = GetParam();
  const scene::SceneSpec spec = small(R"({"physics": ")" + variant + R"("})");
  const RunSummary with = run(spec, true);
  EXPECT_EQ(with.physics_variant, variant);
  EXPECT_EQ(with.last_step.bodies, 8);
  EXPECT_TRUE(with.last_step.objects_moved);
  EXPECT_GT(with.physics_ms.median, 0.0);
  EXPECT_TRUE(with.particles_variant.empty());  // not named: not simulated
  EXPECT_EQ(with.particles_drawn, 0);
  // The frame's time holds the step.
  for (double t : with.frame_times_ms) EXPECT_GT(t, 0.0);
  // Drawn where the bodies are, not on the script's grid.
  const RunSummary without = run(spec, false);
  EXPECT_FALSE(without.simulation_note.empty());
  EXPECT_GT(changed_share(with.image, without.image), 0.01);
}

INSTANTIATE_TEST_SUITE_P(Devices, PhysicsInRun, ::testing::Values("cpu.high", "gpu.high"));

class ParticlesInRun : public ::testing::TestWithParam<const char*> {};

TEST_P(ParticlesInRun, UpdatesAndDrawsEveryParticle) {
  const std::string variant = GetParam();
  const scene::SceneSpec spec = small(R"({"particles": ")" + variant + R"("})");
  const RunSummary with = run(spec, true);
  EXPECT_EQ(with.particles_variant, variant);
  EXPECT_GT(with.last_step.particles_live, 0);
  EXPECT_LE(with.last_step.particles_live, 2000);
  EXPECT_EQ(with.particles_drawn, with.last_step.particles_live);
  EXPECT_GT(with.last_step.particles_updated, 0);
  EXPECT_GT(with.particles_ms.median, 0.0);
  EXPECT_GT(with.particles_draw_ms.median, 0.0);
  EXPECT_FALSE(with.last_step.objects_moved);  // particles move no object
  EXPECT_EQ(with.physics_ms.median, 0.0);
  const RunSummary without = run(spec, false);
  EXPECT_GT(changed_share(with.image, without.image), 0.005);
  // The particles' draw is in the frame's counters: one call per emitter pool, a quad each.
  EXPECT_GE(with.counters.draw_calls, without.counters.draw_calls + 1);
  EXPECT_EQ(with.counters.triangles, without.counters.triangles + 2 * with.particles_drawn);
}

INSTANTIATE_TEST_SUITE_P(Devices, ParticlesInRun, ::testing::Values("cpu.very_high", "gpu.low"));

// A spec that names neither costs nothing: no step, no extras pass, the same picture.
TEST(SimulationInRun, AnUnnamedSubsystemCostsNothing) {
  const scene::SceneSpec spec = small(R"({"shadows": "shadow_map"})");
  const RunSummary with = run(spec, true);
  const RunSummary without = run(spec, false);
  EXPECT_TRUE(with.physics_variant.empty());
  EXPECT_TRUE(with.particles_variant.empty());
  EXPECT_TRUE(with.simulation_note.empty());
  EXPECT_EQ(with.physics_ms.median, 0.0);
  EXPECT_EQ(with.particles_draw_ms.median, 0.0);
  EXPECT_EQ(with.particles_drawn, 0);
  EXPECT_EQ(changed_share(with.image, without.image), 0.0);
}

// Physics moving the casters: the shadow technique is rebuilt over them each frame, timed.
TEST(SimulationInRun, ShadowsFollowTheMovedCasters) {
  const scene::SceneSpec spec = small(R"({"physics": "cpu.high", "shadows": "depth_fail"})");
  const RunSummary with = run(spec, true);
  EXPECT_EQ(with.shadow_technique, "depth_fail");
  EXPECT_GT(with.shadow_rebuild_ms.median, 0.0);
  EXPECT_GT(with.counters.silhouette_edges, 0);
}

// More bodies of the drawn objects' size than the room holds apart: a clear error, not a hang.
TEST(SimulationInRun, TooManyBodiesForTheRoomIsABadSpec) {
  scene::SceneSpec spec = small(R"({"physics": "cpu.high"})");
  spec.objects = 2000;
  try {
    run(spec, true);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("2000 objects"), std::string::npos) << e.what();
  }
}

// `auto` is for the selector: run does not simulate what it was not told.
TEST(SimulationInRun, AutoIsNotSimulated) {
  const RunSummary s = run(small(R"({"physics": "auto", "particles": "auto"})"), true);
  EXPECT_TRUE(s.physics_variant.empty());
  EXPECT_TRUE(s.particles_variant.empty());
  EXPECT_EQ(s.particles_drawn, 0);
}

}  // namespace
}  // namespace frameplan::render
