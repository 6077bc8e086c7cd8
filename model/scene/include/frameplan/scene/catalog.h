// The variant catalog: every subsystem frameplan knows and the variants of each.
//
// A variant is one algorithm or quality grouping of one subsystem, written
// `subsystem.variant` (docs/design.md, "The vocabulary"). Variant ids here are the ids used
// everywhere else: scene specs, FCL knowledge bases, the performance database, reports.
// Physics and particles run on either device, so their variant ids carry it:
// `physics.cpu.high`, `particles.gpu.low`.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace frameplan::scene {

enum class Subsystem : std::uint8_t {
  kShadows,
  kShading,
  kIllumination,
  kReflection,
  kPhysics,
  kParticles,
  kPost,
};

inline constexpr std::array<Subsystem, 7> kAllSubsystems = {
    Subsystem::kShadows, Subsystem::kShading,   Subsystem::kIllumination, Subsystem::kReflection,
    Subsystem::kPhysics, Subsystem::kParticles, Subsystem::kPost};

// "shadows", "shading", ... as in docs/design.md.
std::string_view subsystem_name(Subsystem subsystem);
std::optional<Subsystem> parse_subsystem(std::string_view name);

// Whether the subsystem's variants name a device (cpu or gpu) before the level.
bool has_device(Subsystem subsystem);

// The levels of a subsystem, lowest quality first. For shadows these are the
// algorithms (plus `none`); for physics and particles the levels without the device.
std::span<const std::string_view> levels(Subsystem subsystem);

// Every variant id of a subsystem, without the subsystem prefix: for physics and
// particles each level on each device ("cpu.off", ..., "gpu.very_high").
std::span<const std::string_view> variant_ids(Subsystem subsystem);

// The quality rank of a variant id (0 = lowest), or nullopt for an unknown id. Ranks
// may tie: shadow algorithms are ranked by how exactly they classify pixels as lit or in
// shadow (none < shadow_map < mccool < thakur < chan_durand < depth_fail = octree_sse),
// which is not their cost order (CLAIMS.md, SH row). Device does not change the rank.
std::optional<int> quality_rank(Subsystem subsystem, std::string_view variant_id);

inline bool is_variant(Subsystem subsystem, std::string_view variant_id) {
  return quality_rank(subsystem, variant_id).has_value();
}

// "shadows.chan_durand".
std::string qualified_name(Subsystem subsystem, std::string_view variant_id);

}  // namespace frameplan::scene
