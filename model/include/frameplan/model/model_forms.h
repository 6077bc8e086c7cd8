// Which basis terms each variant's cost is built from, and why (docs/design.md decision 6).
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
//   chan_durand): per light, silhouette extraction over the mesh's edges
//   ("lights*polygons"), the extruded quads, one per silhouette edge
//   ("lights*silhouette": a smooth mesh's silhouette crosses O(sqrt(faces)) of them,
//   work_features.h), and stencil fill of the volumes, which cover a share of the screen
//   ("lights*pixels"); "lights" adds a fixed cost per light pass (state changes, stencil
//   clear, draw calls). octree_sse with static lights keeps its volumes: silhouettes are
//   redone for dynamic lights only ("dynamic_lights*polygons"). Per mesh, the volume a
//   light builds and draws is "lights*volume_triangles": two triangles per unit of each
//   expected silhouette edge's multiplicity plus the caps, which for the open tiger are
//   every face twice (two-sided volumes, boundary edges always extruded), for a closed
//   mesh its lit half twice (scene/mesh_properties.h). Offered where the CPU volume
//   builder runs (depth_fail, chan_durand, octree_sse), not to mccool (volumes rebuilt
//   from a depth map) or thakur (an angular table).
// - the base frame per mesh: the triangles past culling per pass ("raster_triangles": an
//   open mesh is drawn two-sided, every face; a closed one loses its back half).
// - shadow_map: per light, six cube faces drawing the casters ("lights*polygons", drawn
//   without culling) and a fixed number of map texels to
//   clear and fill ("lights"), plus the lookups in the lit pass ("lights*pixels").
// - shading, illumination, reflection, post: screen-space work ("pixels"), per-light
//   shading work ("lights*pixels"), a fixed cost per light pass ("lights") and geometry
//   passes ("polygons"). Illumination low shades only its most important lights, so
//   "lights" there (and for the base under it) is the shaded count, min(lights, 8);
//   "scene_lights" is every light (the ranking and the upload).
// - physics on the CPU: integration and a linear (uniform grid) broad phase per body,
//   "serial*objects" below the world's threading threshold and "parallel +
//   parallel*objects" from it (a fixed cost for waking the threads, a per-body cost of
//   its own); contact pairs grow with the square of the count in a fixed room
//   ("objects^2"), though few spheres touch in the sweep's short runs. On the GPU: a fixed
//   number of dispatches per step ("1") and work per body ("objects").
// - particles: per-particle update ("particles"; each level keeps a fixed share alive),
//   on the CPU split at its threading threshold as physics is; on the GPU a fixed
//   dispatch ("1") and the per-particle update.
// Each list below starts with the fullest form; cross-validation picks among them.
#pragma once

#include <string>
#include <vector>

#include "frameplan/model/basis.h"

namespace frameplan::model {

// Candidate forms for "subsystem.variant" (or "frame.base"); never empty.
std::vector<ModelForm> candidate_forms(const std::string& variant);

}  // namespace frameplan::model
