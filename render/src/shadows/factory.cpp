#include "frameplan/render/shadows/factory.h"

#include <array>
#include <stdexcept>
#include <string>

#include "techniques.h"

namespace frameplan::render {

std::string ShadowSettings::validate() const {
  if (shadow_map_size < 16 || shadow_map_size > 4096 ||
      (shadow_map_size & (shadow_map_size - 1)) != 0) {
    return "shadow_map_size must be a power of two from 16 to 4096, got " +
           std::to_string(shadow_map_size);
  }
  if (!(bias >= 0.0f) || !(slope_bias >= 0.0f)) return "bias and slope_bias must be 0 or more";
  if (!(ambiguity_texels > 0.0f) || !(ambiguity_distance >= 0.0f)) {
    return "ambiguity_texels must be positive and ambiguity_distance 0 or more";
  }
  if (mccool_map_size < 16 || mccool_map_size > 256 || (mccool_map_size & (mccool_map_size - 1)) != 0) {
    return "mccool_map_size must be a power of two from 16 to 256, got " + std::to_string(mccool_map_size);
  }
  if (!(mccool_edge_slope > 0.0f)) return "mccool_edge_slope must be positive";
  if (octree_leaf_triangles < 1) return "octree_leaf_triangles must be at least 1";
  if (octree_max_depth < 0 || octree_max_depth > 12) return "octree_max_depth must be 0..12";
  if (thakur_table_size < 16 || thakur_table_size > 1024) {
    return "thakur_table_size must be 16 to 1024, got " + std::to_string(thakur_table_size);
  }
  return "ok";
}

namespace {
constexpr std::array<std::string_view, 6> kImplemented = {"depth_fail", "shadow_map", "mccool",
                                                          "chan_durand", "octree_sse", "thakur"};
}

bool has_map_size(std::string_view variant_id) {
  return variant_id == "shadow_map" || variant_id == "chan_durand" || variant_id == "mccool" ||
         variant_id == "thakur";
}

bool set_map_size(std::string_view variant_id, int texels, ShadowSettings& settings) {
  if (!has_map_size(variant_id)) return false;
  if (variant_id == "mccool") {
    settings.mccool_map_size = texels;
  } else if (variant_id == "thakur") {
    settings.thakur_table_size = texels;
  } else {  // shadow_map, chan_durand
    settings.shadow_map_size = texels;
  }
  return true;
}

ShadowSettings shadow_settings_for(std::string_view variant_id, const scene::SceneSpec& spec,
                                   ShadowSettings base) {
  if (!spec.shadow_map_size || variant_id == "none") return base;
  const std::string name(variant_id);
  if (!set_map_size(variant_id, *spec.shadow_map_size, base)) {
    throw std::invalid_argument("shadow_map_size: " + name +
                                " has no map or table to size (shadow_map, chan_durand, mccool and "
                                "thakur have)");
  }
  if (const std::string why = base.validate(); why != "ok") {
    throw std::invalid_argument("shadow_map_size " + std::to_string(*spec.shadow_map_size) + " for " +
                                name + ": " + why);
  }
  return base;
}

std::span<const std::string_view> implemented_shadow_variants() { return kImplemented; }

std::unique_ptr<ShadowTechnique> make_shadow_technique(std::string_view variant_id,
                                                       const ShadowSettings& settings) {
  if (variant_id == "none") return nullptr;
  const std::string why = settings.validate();
  if (why != "ok") throw std::invalid_argument("shadow settings: " + why);
  if (variant_id == "depth_fail") return shadows::make_depth_fail(settings);
  if (variant_id == "shadow_map") return shadows::make_shadow_map(settings);
  if (variant_id == "mccool") return shadows::make_mccool(settings);
  if (variant_id == "chan_durand") return shadows::make_chan_durand(settings);
  if (variant_id == "octree_sse") return shadows::make_octree_sse(settings);
  if (variant_id == "thakur") return shadows::make_thakur(settings);
  std::string known;
  for (std::string_view id : kImplemented) known += std::string(known.empty() ? "" : ", ") + std::string(id);
  throw std::invalid_argument("shadow technique \"" + std::string(variant_id) +
                              "\": not a shadow variant this build renders (expected none, " +
                              known + ")");
}

}  // namespace frameplan::render
