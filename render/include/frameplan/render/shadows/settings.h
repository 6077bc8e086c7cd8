// ShadowSettings: the parameters of the shadow algorithms (render/shadows/), one struct
// for all of them; each algorithm reads the fields it uses.
#pragma once

#include <string>

namespace frameplan::render {

struct ShadowSettings {
  // Shadow map edge in texels per view (shadow_map, chan_durand): 512 by default, a
  // power of two from 16 to 4096. The thesis (C4) notes a higher resolution costs frame rate.
  int shadow_map_size = 512;
  // Fit each light's maps (shadow_map, chan_durand, mccool) to the casters it shades: one
  // view when they subtend less than a cube face, else only the cube faces they reach,
  // each cropped to them (render/src/shadows/distance_map.h). false: the whole cube, six
  // full faces, as the thesis's algorithms render it.
  bool fit_maps = true;
  // Constant depth bias in world units, added to the stored distance before the test.
  float bias = 0.05f;
  // Slope-scaled bias: the stored distance also gets slope_bias x the largest screen
  // derivative of the distance in the map (texel units), against acne at grazing light.
  float slope_bias = 2.0f;
  // Percentage-closer filtering for shadow_map: 4 taps, a pixel is shadowed when at least
  // half are (a binary decision, kept as a stencil mark).
  bool pcf = false;
  // chan_durand: a pixel is ambiguous (left to the shadow volumes) when the map's test
  // differs between it and taps `ambiguity_texels` texels away, or when its distance is
  // within `ambiguity_distance` world units of the stored one.
  float ambiguity_texels = 1.5f;
  float ambiguity_distance = 0.6f;
  // mccool: the depth map's edge per view (texels, a power of two from 16 to 256)
  // and the edge detector's slope tolerance (a 2x2 cell is continuous surface when its
  // distances differ by less than mccool_edge_slope texel footprints).
  int mccool_map_size = 128;
  float mccool_edge_slope = 4.0f;
  // octree_sse: leaf capacity (volume triangles) and the deepest level of the octree.
  int octree_leaf_triangles = 64;
  int octree_max_depth = 6;
  // octree_sse: use the SSE2 silhouette kernel (false: the scalar one, for comparison).
  bool sse2 = true;
  // thakur: cells per edge of each of the six faces of the light-centred angular table
  // (16 to 1024; 256 by default, about 0.35 degrees per cell at a face centre). Shadow
  // edges are placed to within half a cell; see render/src/shadows/thakur.cpp.
  int thakur_table_size = 256;

  // "ok" or what is wrong.
  std::string validate() const;
};

}  // namespace frameplan::render
