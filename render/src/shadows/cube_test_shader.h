// The screen-space tests of a cube distance map used by shadow_map (PCF) and chan_durand
// (classification): after the renderer's scene vertex shader (shaders.h), depth EQUAL,
// the fragment is kept (and stencils) when the test named by MODE holds.
#pragma once

namespace frameplan::render::shadows {

// MODE 0: PCF shadowed (at least half of 4 taps `u_texels` texels apart are shadowed).
// MODE 1: chan_durand ambiguous (the centre test and the 4 taps disagree, or the distance
//         is within u_ambiguity_distance of the stored one).
// MODE 2: chan_durand decided-shadowed (not ambiguous, and the centre test shadows).
inline constexpr const char* kCubeTestBody = R"glsl(
in vec3 v_world;
in vec3 v_normal;
flat in vec3 v_albedo;
uniform vec3 u_light_position;
uniform float u_shadow_bias;
uniform float u_texels;          // tap offset in texels
uniform float u_map_size;
uniform float u_ambiguity_distance;
layout(binding = 1) uniform samplerCube u_shadow_cube;
out vec4 o_color;
bool shadowed_along(vec3 dir, float d) {
  return d > texture(u_shadow_cube, dir).r + u_shadow_bias;
}
void main() {
  vec3 dir = v_world - u_light_position;
  float d = length(dir);
  dir /= max(d, 1e-4);
  // Two tangents; one texel spans about 2 / size of the major axis at unit distance.
  vec3 a = abs(dir.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
  vec3 t1 = normalize(cross(dir, a));
  vec3 t2 = cross(dir, t1);
  float major = max(abs(dir.x), max(abs(dir.y), abs(dir.z)));
  float step = u_texels * 2.0 / u_map_size / major;
  int count = 0;
  count += shadowed_along(dir + t1 * step, d) ? 1 : 0;
  count += shadowed_along(dir - t1 * step, d) ? 1 : 0;
  count += shadowed_along(dir + t2 * step, d) ? 1 : 0;
  count += shadowed_along(dir - t2 * step, d) ? 1 : 0;
#if MODE == 0
  if (count < 2) discard;
#else
  float stored = texture(u_shadow_cube, dir).r;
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
