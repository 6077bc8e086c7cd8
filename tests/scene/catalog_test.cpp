#include "frameplan/scene/catalog.h"

#include <gtest/gtest.h>

namespace frameplan::scene {
namespace {

TEST(Catalog, SubsystemNamesRoundTrip) {
  for (Subsystem s : kAllSubsystems) {
    const auto parsed = parse_subsystem(subsystem_name(s));
    ASSERT_TRUE(parsed.has_value()) << subsystem_name(s);
    EXPECT_EQ(*parsed, s);
  }
  EXPECT_FALSE(parse_subsystem("shadow").has_value());
  EXPECT_FALSE(parse_subsystem("").has_value());
}

TEST(Catalog, DesignVariantIdsAreKnown) {
  // docs/design.md, "The vocabulary".
  for (const char* id :
       {"depth_fail", "shadow_map", "mccool", "chan_durand", "thakur", "octree_sse", "none"}) {
    EXPECT_TRUE(is_variant(Subsystem::kShadows, id)) << id;
  }
  for (const char* id : {"low", "medium", "high", "very_high"}) {
    EXPECT_TRUE(is_variant(Subsystem::kShading, id)) << id;
  }
  EXPECT_TRUE(is_variant(Subsystem::kIllumination, "low"));
  EXPECT_TRUE(is_variant(Subsystem::kIllumination, "high"));
  EXPECT_FALSE(is_variant(Subsystem::kIllumination, "medium"));
  EXPECT_TRUE(is_variant(Subsystem::kReflection, "medium"));
  EXPECT_FALSE(is_variant(Subsystem::kReflection, "very_high"));
  EXPECT_TRUE(is_variant(Subsystem::kPost, "high"));
  EXPECT_FALSE(is_variant(Subsystem::kPost, "very_high"));  // CLAIMS.md: T4.13's slip
}

TEST(Catalog, PhysicsAndParticlesNameTheDevice) {
  EXPECT_TRUE(has_device(Subsystem::kPhysics));
  EXPECT_TRUE(has_device(Subsystem::kParticles));
  EXPECT_FALSE(has_device(Subsystem::kShadows));
  EXPECT_TRUE(is_variant(Subsystem::kPhysics, "cpu.very_high"));
  EXPECT_TRUE(is_variant(Subsystem::kPhysics, "gpu.off"));
  EXPECT_FALSE(is_variant(Subsystem::kPhysics, "very_high"));
  EXPECT_FALSE(is_variant(Subsystem::kPhysics, "tpu.high"));
  EXPECT_FALSE(is_variant(Subsystem::kParticles, "cpu.off"));
  EXPECT_TRUE(is_variant(Subsystem::kParticles, "gpu.medium"));
  EXPECT_EQ(variant_ids(Subsystem::kPhysics).size(), 8u);
}

TEST(Catalog, RanksAreOrderedLowestFirst) {
  EXPECT_EQ(quality_rank(Subsystem::kShading, "low"), 0);
  EXPECT_EQ(quality_rank(Subsystem::kShading, "very_high"), 3);
  EXPECT_EQ(quality_rank(Subsystem::kShadows, "none"), 0);
  EXPECT_LT(quality_rank(Subsystem::kShadows, "shadow_map"),
            quality_rank(Subsystem::kShadows, "chan_durand"));
  EXPECT_EQ(quality_rank(Subsystem::kShadows, "depth_fail"),
            quality_rank(Subsystem::kShadows, "octree_sse"));
  EXPECT_EQ(quality_rank(Subsystem::kPhysics, "cpu.high"),
            quality_rank(Subsystem::kPhysics, "gpu.high"));
  EXPECT_EQ(qualified_name(Subsystem::kPhysics, "cpu.high"), "physics.cpu.high");
}

}  // namespace
}  // namespace frameplan::scene
