// The shadow algorithms of the thesis (CLAIMS.md SH row), one ShadowTechnique per catalog
// variant id, each in render/src/shadows/<id>.cpp:
//   depth_fail   stencil shadow volumes, depth-fail counting ("Heidmann" baseline)
//   shadow_map   shadow maps (Williams) for point lights, fitted to the casters
//   mccool       McCool 2000: volumes reconstructed from a depth map's detected edges
//   chan_durand  Chan & Durand 2004 hybrid: map decides, volumes only where ambiguous
//   octree_sse   Rautenbach et al 2008: precomputed volumes per static light in an
//                octree, frustum-culled per frame, SSE2 silhouettes (C1, C2)
//   thakur       Thakur, Cheng & Miura 2003: ridge-edge loops rasterised into a
//                light-centred angular table, shadow by table lookup
#pragma once

#include <memory>
#include <span>
#include <string_view>

#include "frameplan/render/shadow_technique.h"
#include "frameplan/render/shadows/settings.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::render {

// nullptr for "none". Throws std::invalid_argument naming the id when it is no shadow
// variant this factory builds, or when `settings` do not validate.
std::unique_ptr<ShadowTechnique> make_shadow_technique(std::string_view variant_id,
                                                       const ShadowSettings& settings = {});

// The variant ids make_shadow_technique builds (without "none").
std::span<const std::string_view> implemented_shadow_variants();

// Sets `variant`'s map (or table) edge to `texels` in `settings`: shadow_map_size for
// shadow_map and chan_durand, mccool_map_size for mccool, thakur_table_size for thakur.
// False, settings untouched, for a variant without one. The result may not validate
// (each has its own range: ShadowSettings).
bool set_map_size(std::string_view variant_id, int texels, ShadowSettings& settings);
// Whether `variant_id` has a map (or table) that set_map_size sizes.
bool has_map_size(std::string_view variant_id);

// `base` with what `spec` asks of `variant_id`'s parameters: its shadow_map_size as the
// variant's map (or table) edge. Throws std::invalid_argument naming the variant and the
// key when the variant has no map or the size is outside its range.
ShadowSettings shadow_settings_for(std::string_view variant_id, const scene::SceneSpec& spec,
                                   ShadowSettings base = {});

}  // namespace frameplan::render
