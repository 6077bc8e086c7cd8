// Effect presets in data/effects (thesis PA): every shipped preset loads and runs; errors name
// the file and the JSON path.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "frameplan/sim/particles/effects.h"
#include "frameplan/sim/particles/particle_system.h"

namespace frameplan::sim::particles {
namespace {

const std::string kDir = std::string(FRAMEPLAN_SOURCE_DIR) + "/data/effects/";

std::string error_of(const std::string& text) {
  try {
    parse_effect_preset(text, "bad.json");
  } catch (const EffectError& e) {
    return e.what();
  }
  return "";
}

TEST(Effects, EveryShippedPresetLoadsAndRunsAtEveryLevel) {
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kDir)) {
    if (entry.path().extension() == ".json") ++files;
  }
  EXPECT_EQ(files, effect_preset_names().size());
  for (const std::string& name : effect_preset_names()) {
    const EffectPreset preset = read_effect_preset(kDir + name + ".json");
    EXPECT_EQ(preset.name, name);
    EXPECT_FALSE(preset.emitters.empty());
    std::size_t full = 0;
    for (ParticleLevel l : {ParticleLevel::kVeryHigh, ParticleLevel::kLow}) {
      ParticleSettings s;
      s.level = l;
      ParticleSystem sys(s);
      for (const EmitterSettings& e : preset.emitters) sys.add_emitter(e);
      for (int k = 0; k < 60; ++k) sys.step(1.0 / 60);
      EXPECT_GT(sys.count(), 0u) << name;
      for (std::size_t k = 0; k < sys.emitter_count(); ++k) {
        const ParticlePool& p = sys.pool(k);
        for (std::size_t i = 0; i < p.size(); ++i) ASSERT_TRUE(std::isfinite(p.px[i]) && std::isfinite(p.py[i])) << name;
      }
      if (l == ParticleLevel::kVeryHigh) {
        full = sys.count();
        EXPECT_LE(full, 9000u) << name;  // thesis range 1500-9000 per effect
      } else {
        EXPECT_NEAR(static_cast<double>(sys.count()), 0.25 * full, 0.05 * full + 2) << name;
      }
    }
  }
}

TEST(Effects, ErrorsNameFileAndJsonPath) {
  const std::string bad_rate = R"({"name": "x", "emitters": [{"rate_per_s": -3}]})";
  EXPECT_NE(error_of(bad_rate).find("bad.json: /emitters/0/rate_per_s: expected a number >= 0"), std::string::npos)
      << error_of(bad_rate);
  const std::string unknown = R"({"emitters": [{"rat_per_s": 3}]})";
  EXPECT_NE(error_of(unknown).find("bad.json: /emitters/0/rat_per_s: unknown key"), std::string::npos);
  const std::string vec = R"({"emitters": [{"position": [0, "up", 0]}]})";
  EXPECT_NE(error_of(vec).find("/emitters/0/position/1: expected a number"), std::string::npos);
  const std::string kind = R"({"emitters": [{"velocity": {"kind": "cone"}}]})";
  EXPECT_NE(error_of(kind).find("/emitters/0/velocity/kind: expected \"box\" or \"sphere\""), std::string::npos);
  const std::string ttl = R"({"emitters": [{"time_to_live_s": [2, 1]}]})";
  EXPECT_NE(error_of(ttl).find("/emitters/0/time_to_live_s: expected min <= max"), std::string::npos);
  EXPECT_NE(error_of(R"({"name": "x"})").find("bad.json: /: missing key \"emitters\""), std::string::npos);
  const std::string broken = "{\n  \"emitters\": [\n    {\"rate_per_s\": 3,}\n  ]\n}";
  EXPECT_NE(error_of(broken).find("bad.json:3:"), std::string::npos) << error_of(broken);
  EXPECT_NE(error_of(broken).find("invalid JSON"), std::string::npos);
  try {
    read_effect_preset(kDir + "no_such_effect.json");
    FAIL() << "expected EffectError";
  } catch (const EffectError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_effect.json: cannot open file"), std::string::npos);
  }
}

}  // namespace
}  // namespace frameplan::sim::particles
