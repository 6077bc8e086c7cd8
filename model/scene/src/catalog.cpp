#include "frameplan/scene/catalog.h"

#include <algorithm>

namespace frameplan::scene {
namespace {

struct SubsystemEntry {
  std::string_view name;
  bool has_device;
  std::span<const std::string_view> levels;
  std::span<const int> level_ranks;
  std::span<const std::string_view> variant_ids;
};

constexpr std::string_view kShadowLevels[] = {"none",        "shadow_map", "mccool",    "thakur",
                                              "chan_durand", "depth_fail", "octree_sse"};
constexpr int kShadowRanks[] = {0, 1, 2, 3, 4, 5, 5};
constexpr std::string_view kFourLevels[] = {"low", "medium", "high", "very_high"};
constexpr std::string_view kThreeLevels[] = {"low", "medium", "high"};
constexpr std::string_view kTwoLevels[] = {"low", "high"};
constexpr std::string_view kPhysicsLevels[] = {"off", "low", "high", "very_high"};
constexpr int kIdentityRanks[] = {0, 1, 2, 3};

constexpr std::string_view kPhysicsVariants[] = {"cpu.off", "cpu.low", "cpu.high", "cpu.very_high",
                                                 "gpu.off", "gpu.low", "gpu.high", "gpu.very_high"};
constexpr std::string_view kParticleVariants[] = {"cpu.low",       "cpu.medium",   "cpu.high",
                                                  "cpu.very_high", "gpu.low",      "gpu.medium",
                                                  "gpu.high",      "gpu.very_high"};

constexpr std::array<SubsystemEntry, 7> kEntries = {{
    {"shadows", false, kShadowLevels, kShadowRanks, kShadowLevels},
    {"shading", false, kFourLevels, kIdentityRanks, kFourLevels},
    {"illumination", false, kTwoLevels, {kIdentityRanks, 2}, kTwoLevels},
    {"reflection", false, kThreeLevels, {kIdentityRanks, 3}, kThreeLevels},
    {"physics", true, kPhysicsLevels, kIdentityRanks, kPhysicsVariants},
    {"particles", true, kFourLevels, kIdentityRanks, kParticleVariants},
    {"post", false, kThreeLevels, {kIdentityRanks, 3}, kThreeLevels},
}};

const SubsystemEntry& entry(Subsystem subsystem) {
  return kEntries[static_cast<std::size_t>(subsystem)];
}

std::optional<int> level_rank(const SubsystemEntry& e, std::string_view level) {
  for (std::size_t i = 0; i < e.levels.size(); ++i) {
    if (e.levels[i] == level) return e.level_ranks[i];
  }
  return std::nullopt;
}

}  // namespace

std::string_view subsystem_name(Subsystem subsystem) { return entry(subsystem).name; }

std::optional<Subsystem> parse_subsystem(std::string_view name) {
  for (Subsystem s : kAllSubsystems) {
    if (entry(s).name == name) return s;
  }
  return std::nullopt;
}

bool has_device(Subsystem subsystem) { return entry(subsystem).has_device; }

std::span<const std::string_view> levels(Subsystem subsystem) { return entry(subsystem).levels; }

std::span<const std::string_view> variant_ids(Subsystem subsystem) {
  return entry(subsystem).variant_ids;
}

std::optional<int> quality_rank(Subsystem subsystem, std::string_view variant_id) {
  const SubsystemEntry& e = entry(subsystem);
  if (!e.has_device) return level_rank(e, variant_id);
  const std::size_t dot = variant_id.find('.');
  if (dot == std::string_view::npos) return std::nullopt;
  const std::string_view device = variant_id.substr(0, dot);
  if (device != "cpu" && device != "gpu") return std::nullopt;
  return level_rank(e, variant_id.substr(dot + 1));
}

std::string qualified_name(Subsystem subsystem, std::string_view variant_id) {
  std::string out(subsystem_name(subsystem));
  out += '.';
  out += variant_id;
  return out;
}

}  // namespace frameplan::scene
