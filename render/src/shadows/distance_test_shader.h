// The screen-space tests of a light's distance map (distance_map.h) used by shadow_map
// (PCF) and chan_durand (classification): after the renderer's scene vertex shader
// (shaders.h), depth EQUAL, the fragment is kept (and stencils) when the test named by
// MODE holds. Taps are `u_texels` texels apart in the view the fragment's direction falls
// in, so they follow the map's resolution wherever the map is fitted.
#pragma once

#include "../glsl_blocks.h"

namespace frameplan::render::shadows {

// MODE 0: PCF shadowed (at least half of 4 taps are shadowed).
// MODE 1: chan_durand ambiguous (the centre test and the 4 taps disagree, or the distance
//         is within u_ambiguity_distance of the stored one).
// MODE 2: chan_durand decided-shadowed (not ambiguous, and the centre test shadows).
inline constexpr const char* kDistanceTestBody = FRAMEPLAN_GLSL_SHADOW_LOOKUP R"glsl(
in vec3 v_world;
in vec3 v_normal;
flat in vec3 v_albedo;
uniform vec3 u_light_position;
uniform float u_shadow_bias;
uniform float u_texels;          // tap offset in texels
uniform float u_map_size;
uniform float u_ambiguity_distance;
out vec4 o_color;
void main() {
  vec3 dir = v_world - u_light_position;
  float d = length(dir);
  int layer;
  vec2 uv;
  // No view covers the direction: no caster there, lit and not ambiguous.
  if (!shadow_locate(u_light_position, dir, layer, uv)) discard;
  float step = u_texels / u_map_size;
  int count = 0;
  count += d > shadow_stored(layer, uv + vec2(step, 0.0)) + u_shadow_bias ? 1 : 0;
  count += d > shadow_stored(layer, uv - vec2(step, 0.0)) + u_shadow_bias ? 1 : 0;
  count += d > shadow_stored(layer, uv + vec2(0.0, step)) + u_shadow_bias ? 1 : 0;
  count += d > shadow_stored(layer, uv - vec2(0.0, step)) + u_shadow_bias ? 1 : 0;
#if MODE == 0
  if (count < 2) discard;
#else
  float stored = shadow_stored(layer, uv);
  bool centre = d > stored + u_shadow_bias;
  bool ambiguous = (count != 0 && count != 4) || (centre != (count == 4)) ||
                   abs(d - stored) < u_ambiguity_distance;
#if MODE == 1
  if (!ambiguous) discard;
#else
  if (ambiguous || !centre) discard;
#endif
#endif
  o_color = vec4(1.0);
}
)glsl";

}  // namespace frameplan::render::shadows
