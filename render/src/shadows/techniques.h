// The per-variant constructors behind make_shadow_technique (factory.h), one per file.
#pragma once

#include <memory>

#include "frameplan/render/shadow_technique.h"
#include "frameplan/render/shadows/settings.h"

namespace frameplan::render::shadows {

std::unique_ptr<ShadowTechnique> make_depth_fail(const ShadowSettings& settings);
std::unique_ptr<ShadowTechnique> make_shadow_map(const ShadowSettings& settings);
std::unique_ptr<ShadowTechnique> make_mccool(const ShadowSettings& settings);
std::unique_ptr<ShadowTechnique> make_chan_durand(const ShadowSettings& settings);
std::unique_ptr<ShadowTechnique> make_octree_sse(const ShadowSettings& settings);
std::unique_ptr<ShadowTechnique> make_thakur(const ShadowSettings& settings);

}  // namespace frameplan::render::shadows
