// GLSL (4.50 core) of the shading and illumination groupings (private to render/src/).
// One vertex shader for the base and the lit passes (invariant gl_Position, so the lit
// passes' depth EQUAL meets the base pass exactly), and two fragment bodies compiled
// after a header of #defines (grouping_header() in groupings.h):
//   SHADING 0..4   0: illumination only (Lambert), 1 low .. 4 very_high
//   LIGHT_MAP      room light map (low, medium)      NORMAL_MAP  (medium and up)
//   SPECULAR       Blinn-Phong (medium and up)       FOG         volumetric (medium and up)
//   DETAILED       per-texel gloss + Schlick (high)  PARALLAX    occlusion mapping (very_high)
//   HDR            no clamping (very_high)           OCCLUSION   local-light occlusion (LI high)
//   SHADOW_DISTANCE the shadow technique's distance map at unit 1 (kDistanceMap)
// Texture units: 1 shadow cube, 2 albedo detail, 3 normal (rgb) + height (a), 4 light map.
// Storage buffer binding 1: the occluder spheres (vec4 centre, radius).
#pragma once

#include "../glsl_blocks.h"

namespace frameplan::render::shaders {

inline constexpr const char* kGroupedVertex = FRAMEPLAN_GLSL_FRAME_BLOCK FRAMEPLAN_GLSL_INSTANCE_ATTRIBUTES R"glsl(
out vec3 v_world;
out vec3 v_normal;
flat out vec3 v_albedo;
flat out float v_is_object;  // albedo alpha: 1 objects, 0 the room
invariant gl_Position;
void main() {
  mat4 model = mat4(a_model0, a_model1, a_model2, a_model3);
  vec4 world = model * vec4(a_position, 1.0);
  v_world = world.xyz;
  v_normal = mat3(model) * a_normal;
  v_albedo = a_albedo.rgb;
  v_is_object = a_albedo.a;
  gl_Position = frame.view_proj * world;
}
)glsl";

// Shared by the base and lit fragment bodies: the surface at this fragment.
inline constexpr const char* kSurfaceCommon = FRAMEPLAN_GLSL_FRAME_BLOCK R"glsl(
in vec3 v_world;
in vec3 v_normal;
flat in vec3 v_albedo;
flat in float v_is_object;
out vec4 o_color;
#if SHADING > 0
layout(binding = 2) uniform sampler2D u_albedo_tex;
layout(binding = 3) uniform sampler2D u_normal_height;
uniform float u_parallax_scale;
uniform int u_parallax_max_steps;
#endif
#if FOG
uniform float u_fog_density;
#endif
struct Surface {
  vec3 n;        // shading normal, facing the viewer's side
  vec3 geo_n;    // geometric normal, same side
  vec3 albedo;
  float gloss;   // 0..1
};
#if PARALLAX
// Parallax occlusion mapping: march the view ray through the height field (height 1 =
// surface, 0 = deepest) in tangent space, then interpolate between the last two layers.
// At grazing angles the tangent-space view z is clamped to 0.1, bounding the offset to
// 10 x scale, and the step count grows to u_parallax_max_steps.
vec2 parallax_uv(vec2 uv, vec3 view_t) {
  float vz = max(view_t.z, 0.1);
  int steps = int(mix(float(u_parallax_max_steps), 8.0, clamp(vz, 0.0, 1.0)));
  float layer = 1.0 / float(steps);
  vec2 delta = view_t.xy / vz * u_parallax_scale * layer;
  vec2 cur = uv;
  float depth = 0.0;
  float h = 1.0 - textureLod(u_normal_height, cur, 0.0).a;
  for (int i = 0; i < 64; ++i) {
    if (i >= steps || depth >= h) break;
    cur -= delta;
    depth += layer;
    h = 1.0 - textureLod(u_normal_height, cur, 0.0).a;
  }
  vec2 prev = cur + delta;
  float after = h - depth;
  float before = (1.0 - textureLod(u_normal_height, prev, 0.0).a) - (depth - layer);
  float denom = after - before;
  float w = abs(denom) > 1e-6 ? clamp(after / denom, 0.0, 1.0) : 0.0;
  return mix(cur, prev, w);
}
#endif
Surface surface() {
  Surface s;
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  s.geo_n = n;
  s.n = n;
  s.albedo = v_albedo;
  s.gloss = 0.5;
#if SHADING > 0
  // Texture coordinates and tangent frame from the normal's dominant axis (room walls
  // are axis aligned; objects get a box projection).
  vec3 a = abs(n);
  vec2 uv;
  vec3 t;
  vec3 b;
  if (a.x >= a.y && a.x >= a.z) {
    uv = v_world.zy; t = vec3(0.0, 0.0, 1.0); b = vec3(0.0, 1.0, 0.0);
  } else if (a.y >= a.z) {
    uv = v_world.xz; t = vec3(1.0, 0.0, 0.0); b = vec3(0.0, 0.0, 1.0);
  } else {
    uv = v_world.xy; t = vec3(1.0, 0.0, 0.0); b = vec3(0.0, 1.0, 0.0);
  }
  uv *= v_is_object > 0.5 ? 0.5 : 0.1;
  t = normalize(t - n * dot(n, t));
  b = normalize(b - n * dot(n, b) - t * dot(t, b));
#if PARALLAX
  vec3 view = normalize(frame.eye.xyz - v_world);
  uv = parallax_uv(uv, vec3(dot(view, t), dot(view, b), dot(view, n)));
#endif
  vec4 detail = texture(u_albedo_tex, uv);
  s.albedo = v_albedo * detail.rgb;
  s.gloss = detail.a;
#if NORMAL_MAP
  vec3 nt = texture(u_normal_height, uv).rgb * 2.0 - 1.0;
  s.n = normalize(t * nt.x + b * nt.y + n * nt.z);
#endif
#endif
  return s;
}
#if FOG
// Fog transmittance from the eye to the fragment.
float fog_transmittance(float dist) { return exp(-u_fog_density * dist); }
#endif
vec3 finish(vec3 c) {
#if HDR
  return min(c, vec3(60000.0));  // stays finite in RGBA16F
#else
  return c;
#endif
}
)glsl";

inline constexpr const char* kBaseFragment = R"glsl(
uniform vec3 u_ambient;
#if SHADING > 0
uniform vec3 u_dir_direction;  // towards the light
uniform vec3 u_dir_color;
#endif
#if LIGHT_MAP
layout(binding = 4) uniform sampler2D u_light_map;  // 6 walls side by side
uniform float u_room_half;
vec3 light_map(vec3 geo_n) {
  // Wall index: axis * 2 + (inward normal positive ? 0 : 1), as baked (shading.cpp).
  vec3 a = abs(geo_n);
  int axis = (a.x >= a.y && a.x >= a.z) ? 0 : (a.y >= a.z ? 1 : 2);
  float sgn = axis == 0 ? geo_n.x : (axis == 1 ? geo_n.y : geo_n.z);
  int wall = axis * 2 + (sgn > 0.0 ? 0 : 1);
  vec2 p = axis == 0 ? v_world.yz : (axis == 1 ? v_world.xz : v_world.xy);
  vec2 uv = clamp(p / (2.0 * u_room_half) + 0.5, 0.0, 1.0);
  vec2 size = vec2(textureSize(u_light_map, 0));
  uv = clamp(uv, vec2(0.5 / size.y), vec2(1.0 - 0.5 / size.y));
  return texture(u_light_map, vec2((float(wall) + uv.x) / 6.0, uv.y)).rgb;
}
#endif
void main() {
  Surface s = surface();
  vec3 c = s.albedo * u_ambient;
#if LIGHT_MAP
  if (v_is_object < 0.5) c += s.albedo * light_map(s.geo_n);
#endif
#if SHADING > 0
  float ndl = max(dot(s.n, u_dir_direction), 0.0);
  c += s.albedo * u_dir_color * ndl;
#if SPECULAR
  vec3 v = normalize(frame.eye.xyz - v_world);
  vec3 h = normalize(u_dir_direction + v);
  float sp = max(dot(s.n, h), 0.0);
  sp *= sp; sp *= sp; sp *= sp; sp *= sp; sp *= sp;
  c += ndl > 0.0 ? u_dir_color * 0.25 * sp : vec3(0.0);
#endif
#endif
#if FOG
  float T = fog_transmittance(length(v_world - frame.eye.xyz));
  c = c * T + u_ambient * 0.6 * (1.0 - T);
#endif
  o_color = vec4(finish(c), 1.0);
}
)glsl";

inline constexpr const char* kLitFragment = R"glsl(
uniform vec3 u_light_position;
uniform vec3 u_light_color;
uniform float u_light_range;
#if LIGHT_MAP
uniform int u_light_baked;  // this light is in the room's light map
#endif
#if SHADOW_DISTANCE
uniform float u_shadow_bias;
)glsl" FRAMEPLAN_GLSL_SHADOW_LOOKUP R"glsl(
#endif
#if OCCLUSION
struct Occluder { vec4 sphere; };
layout(std430, binding = 1) readonly buffer Occluders { Occluder occluders[]; };
uniform int u_occluder_count;
float local_visibility(vec3 p, vec3 l, float d) {
  float vis = 1.0;
  for (int k = 0; k < u_occluder_count; ++k) {
    vec4 sph = occluders[k].sphere;
    vec3 pc = sph.xyz - p;
    if (dot(pc, pc) < sph.w * sph.w) continue;  // the fragment's own object
    float t = clamp(dot(pc, l), 0.0, d);
    float dist = length(pc - l * t);
    vis *= smoothstep(0.5 * sph.w, sph.w, dist);
  }
  return vis;
}
#endif
void main() {
  // The triangle's own normal, turned to the viewer: a triangle facing away from the
  // light gets none of it (the shadow terminator; shaders.h's lit pass does the same).
  vec3 g = cross(dFdx(v_world), dFdy(v_world));
  if (dot(g, frame.eye.xyz - v_world) < 0.0) g = -g;
#if LIGHT_MAP
  if (u_light_baked != 0 && v_is_object < 0.5) discard;
#endif
  vec3 to_light = u_light_position - v_world;
  float d = length(to_light);
  vec3 l = to_light / max(d, 1e-4);
#if SHADOW_DISTANCE
  if (shadow_map_shadows(u_light_position, v_world, u_shadow_bias)) discard;
#endif
  Surface s = surface();
  float ndl = max(dot(s.n, l), 0.0);
  if (dot(s.geo_n, l) <= 0.0 || dot(g, l) <= 0.0) ndl = 0.0;
  float q = d / u_light_range;
  float attenuation = 1.0 / (1.0 + q * q);
#if OCCLUSION
  attenuation *= local_visibility(v_world, l, d);
#endif
  vec3 c = s.albedo * ndl;
#if SPECULAR
  vec3 v = normalize(frame.eye.xyz - v_world);
  vec3 h = normalize(l + v);
  float nh = max(dot(s.n, h), 0.0);
#if DETAILED
  // Per-texel gloss picks the exponent (16..128, normalised), Schlick weights it.
  float e = mix(16.0, 128.0, s.gloss);
  float f = 0.04 + 0.96 * pow(1.0 - max(dot(h, v), 0.0), 5.0);
  float sp = (e + 8.0) / 25.1327 * pow(nh, e) * f;
#else
  float sp = nh;
  sp *= sp; sp *= sp; sp *= sp; sp *= sp; sp *= sp;
  sp *= 0.25;
#endif
  c += ndl > 0.0 ? vec3(sp) : vec3(0.0);
#endif
  c *= u_light_color * attenuation;
#if FOG
  float dist = length(v_world - frame.eye.xyz);
  c *= fog_transmittance(dist);
  // In-scattering of this light along the view ray (isotropic, without extinction
  // inside the integral): sigma * colour * integral over t in [0, dist] of the
  // attenuation 1 / (1 + (|e + t v - L| / range)^2) =
  //   range^2 / a * (atan((dist - t0) / a) + atan(t0 / a)),  a^2 = range^2 + h^2.
  vec3 vdir = (v_world - frame.eye.xyz) / max(dist, 1e-4);
  vec3 el = u_light_position - frame.eye.xyz;
  float t0 = dot(el, vdir);
  float h2 = max(dot(el, el) - t0 * t0, 0.0);
  float a = sqrt(u_light_range * u_light_range + h2);
  float inscatter = u_light_range * u_light_range / a * (atan((dist - t0) / a) + atan(t0 / a));
  c += u_light_color * (u_fog_density * 0.25 * inscatter);
#endif
  o_color = vec4(finish(c), 1.0);
}
)glsl";

}  // namespace frameplan::render::shaders
