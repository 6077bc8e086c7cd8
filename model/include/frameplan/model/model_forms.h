// Which basis terms each variant's cost is built from, and why (DESIGN.md decision 6).
//
// A variant's model predicts its *increment* over the base frame: the frame time with
// the variant minus the frame time of the same scene with no subsystem (the variant
// `frame.base`: depth/ambient pass plus one additive pass per light). The base frame has
// its own model. Composition adds them back (composition.h).
//
// Terms, from what the algorithms do per frame:
// - frame.base: clears and swaps ("1"), the ambient pass over the geometry ("polygons")
//   and the screen ("pixels"), and per light an additive pass that redraws the geometry
//   ("lights*polygons") and shades the covered pixels ("lights*pixels").
// - shadow volumes (depth_fail, octree_sse with dynamic lights, mccool, thakur,
//   chan_durand): per light, silhouette extraction and volume extrusion over the mesh's
//   edges ("lights*polygons") and stencil fill of the volumes, which cover a share of
//   the screen ("lights*pixels"); "lights" adds a fixed cost per light pass (state
//   changes, stencil clear, draw calls). octree_sse with static lights keeps its volumes:
//   silhouettes are redone for dynamic lights only ("dynamic_lights*polygons").
// - shadow_map: per light, six cube faces drawing the casters ("lights*polygons") and a
//   fixed number of map texels to clear and fill ("lights"), plus the lookups in the lit
//   pass ("lights*pixels").
// - shading, illumination, reflection, post: screen-space work ("pixels"), per-light
//   shading work ("lights*pixels") and geometry passes ("polygons").
// - physics: integration per object ("objects") and contacts, whose candidate pairs grow
//   with the square of the density ("objects^2").
// - particles: per-particle update and draw ("particles").
// Each list below starts with the fullest form; cross-validation picks among them.
#pragma once

#include <string>
#include <vector>

#include "frameplan/model/basis.h"

namespace frameplan::model {

// Candidate forms for "subsystem.variant" (or "frame.base"); never empty.
std::vector<ModelForm> candidate_forms(const std::string& variant);

}  // namespace frameplan::model
