// GLSL (4.50 core) of the post-processing chain and the ambient occlusion pass (private
// to render/src/). All are full-screen triangles (shadows/gl_util.h kFullscreenVertex).
#pragma once

namespace frameplan::render::shaders {

// Screen-space ambient occlusion from a depth texture (unit 0): view-space positions
// from the inverse projection, the normal from the position's screen derivatives, 12
// hemisphere samples (fixed kernel) turned per pixel by a hashed angle; a sample counts
// as occluded when the depth buffer holds a surface in front of it within the radius.
// Output: visibility in [u_floor, 1] (R).
inline constexpr const char* kSsaoFragment = R"glsl(
#version 450 core
layout(binding = 0) uniform sampler2D u_depth;
uniform mat4 u_projection;
uniform mat4 u_inv_projection;
uniform vec2 u_texel;
uniform float u_radius;
uniform float u_strength;
out vec4 o_color;
vec3 view_position(vec2 uv) {
  float z = texture(u_depth, uv).r;
  vec4 p = u_inv_projection * vec4(uv * 2.0 - 1.0, z * 2.0 - 1.0, 1.0);
  return p.xyz / p.w;
}
const vec3 kKernel[12] = vec3[](
  vec3(0.53, 0.10, 0.36), vec3(-0.42, 0.31, 0.22), vec3(0.12, -0.58, 0.41),
  vec3(-0.21, -0.27, 0.15), vec3(0.70, -0.32, 0.52), vec3(-0.64, -0.55, 0.33),
  vec3(0.05, 0.82, 0.47), vec3(0.33, 0.44, 0.12), vec3(-0.15, 0.12, 0.86),
  vec3(0.88, 0.21, 0.27), vec3(-0.81, 0.38, 0.40), vec3(0.27, -0.19, 0.09));
void main() {
  vec2 uv = gl_FragCoord.xy * u_texel;
  float depth = texture(u_depth, uv).r;
  if (depth >= 1.0) { o_color = vec4(1.0); return; }
  vec3 p = view_position(uv);
  vec3 n = normalize(cross(dFdx(p), dFdy(p)));
  if (dot(n, p) > 0.0) n = -n;
  float angle = fract(sin(dot(gl_FragCoord.xy, vec2(12.9898, 78.233))) * 43758.5453) * 6.2831853;
  vec3 r = vec3(cos(angle), sin(angle), 0.0);
  vec3 t = normalize(r - n * dot(r, n));
  if (any(isnan(t))) t = abs(n.x) < 0.9 ? normalize(cross(n, vec3(1, 0, 0))) : normalize(cross(n, vec3(0, 1, 0)));
  vec3 b = cross(n, t);
  float occluded = 0.0;
  for (int i = 0; i < 12; ++i) {
    vec3 k = kKernel[i];
    vec3 sp = p + (t * k.x + b * k.y + n * k.z) * u_radius;
    vec4 clip = u_projection * vec4(sp, 1.0);
    if (clip.w <= 1e-4) continue;
    vec2 suv = clip.xy / clip.w * 0.5 + 0.5;
    if (any(lessThan(suv, vec2(0.0))) || any(greaterThan(suv, vec2(1.0)))) continue;
    float scene_z = view_position(suv).z;
    float range = smoothstep(0.0, 1.0, u_radius / max(abs(p.z - scene_z), 1e-4));
    occluded += (scene_z >= sp.z + 0.02 * u_radius ? 1.0 : 0.0) * range;
  }
  float visibility = 1.0 - u_strength * occluded / 12.0;
  o_color = vec4(clamp(visibility, 0.0, 1.0));
}
)glsl";

// Bloom bright pass: what exceeds the threshold, at the target's (half) resolution.
inline constexpr const char* kBrightFragment = R"glsl(
#version 450 core
layout(binding = 0) uniform sampler2D u_scene;
uniform vec2 u_texel;      // of the output
uniform float u_threshold;
out vec4 o_color;
void main() {
  vec2 uv = gl_FragCoord.xy * u_texel;
  vec3 c = min(texture(u_scene, uv).rgb, vec3(60000.0));
  float luma = dot(c, vec3(0.2126, 0.7152, 0.0722));
  float k = max(luma - u_threshold, 0.0) / max(luma, 1e-4);
  o_color = vec4(c * k, 1.0);
}
)glsl";

// Separable 9-tap gaussian (sigma ~ 2 texels) along u_direction (in texels).
inline constexpr const char* kBlurFragment = R"glsl(
#version 450 core
layout(binding = 0) uniform sampler2D u_source;
uniform vec2 u_texel;
uniform vec2 u_direction;
out vec4 o_color;
const float kWeight[5] = float[](0.2270270270, 0.1945945946, 0.1216216216, 0.0540540541, 0.0162162162);
void main() {
  vec2 uv = gl_FragCoord.xy * u_texel;
  vec3 c = texture(u_source, uv).rgb * kWeight[0];
  for (int i = 1; i < 5; ++i) {
    vec2 o = u_direction * u_texel * float(i);
    c += (texture(u_source, uv + o).rgb + texture(u_source, uv - o).rgb) * kWeight[i];
  }
  o_color = vec4(c, 1.0);
}
)glsl";

// The composite: displacement, depth of field, motion blur, ambient occlusion, bloom,
// halos, then the tone map (HDR) or a clamp. Defines: DISPLACE, DOF, MOTION_BLUR, AO,
// BLOOM, HALO, HDR. Units: 0 scene colour, 1 depth, 2 bloom, 3 AO, 4 displacement map.
// Storage buffer binding 2: the lights (vec4 position, vec4 colour).
inline constexpr const char* kCompositeFragment = R"glsl(
layout(binding = 0) uniform sampler2D u_scene;
layout(binding = 1) uniform sampler2D u_depth;
layout(binding = 2) uniform sampler2D u_bloom;
layout(binding = 3) uniform sampler2D u_ao;
layout(binding = 4) uniform sampler2D u_displacement;
uniform vec2 u_texel;
uniform vec2 u_size;
uniform float u_near;
uniform float u_far;
uniform float u_bloom_intensity;
uniform float u_displace_px;
uniform float u_focus;
uniform float u_aperture;
uniform float u_max_blur_px;
uniform mat4 u_view_proj;
uniform mat4 u_inv_view_proj;
uniform mat4 u_prev_view_proj;
uniform float u_halo_intensity;
uniform float u_halo_radius_px;
uniform int u_light_count;
uniform float u_exposure;
struct Light { vec4 position; vec4 color; };
layout(std430, binding = 2) readonly buffer Lights { Light lights[]; };
out vec4 o_color;
vec3 fetch(vec2 uv) { return min(texture(u_scene, uv).rgb, vec3(60000.0)); }
float linear_depth(float z) {
  float ndc = z * 2.0 - 1.0;
  return 2.0 * u_near * u_far / max(u_far + u_near - ndc * (u_far - u_near), 1e-6);
}
const vec2 kDisc[16] = vec2[](
  vec2(0.0, 0.0), vec2(0.54, 0.0), vec2(-0.27, 0.47), vec2(-0.27, -0.47),
  vec2(0.0, 1.0), vec2(0.87, 0.5), vec2(0.87, -0.5), vec2(0.0, -1.0),
  vec2(-0.87, -0.5), vec2(-0.87, 0.5), vec2(0.5, 0.32), vec2(-0.6, 0.1),
  vec2(0.2, -0.75), vec2(0.35, 0.8), vec2(-0.45, -0.8), vec2(0.7, -0.2));
void main() {
  vec2 uv = gl_FragCoord.xy * u_texel;
#if DISPLACE
  uv += (texture(u_displacement, uv * u_size / 64.0).rg * 2.0 - 1.0) * u_displace_px * u_texel;
#endif
  vec3 c = fetch(uv);
#if DOF
  {
    float z = linear_depth(texture(u_depth, uv).r);
    float coc = clamp(u_aperture * abs(z - u_focus) / max(z, 1e-3), 0.0, u_max_blur_px);
    if (coc > 0.5) {
      vec3 sum = vec3(0.0);
      float weight = 0.0;
      for (int i = 0; i < 16; ++i) {
        vec2 suv = uv + kDisc[i] * coc * u_texel;
        float sz = linear_depth(texture(u_depth, suv).r);
        float scoc = clamp(u_aperture * abs(sz - u_focus) / max(sz, 1e-3), 0.0, u_max_blur_px);
        // A sharper sample behind does not bleed onto a blurred one in front of it.
        float w = sz < z ? 1.0 : clamp(scoc / max(coc, 1e-3), 0.0, 1.0);
        w = max(w, 0.05);
        sum += fetch(suv) * w;
        weight += w;
      }
      c = sum / weight;
    }
  }
#endif
#if MOTION_BLUR
  {
    float z = texture(u_depth, uv).r;
    vec4 world = u_inv_view_proj * vec4(uv * 2.0 - 1.0, z * 2.0 - 1.0, 1.0);
    world /= world.w;
    vec4 prev = u_prev_view_proj * world;
    vec2 prev_uv = prev.w > 1e-4 ? prev.xy / prev.w * 0.5 + 0.5 : uv;
    vec2 velocity = uv - prev_uv;
    float len = length(velocity * u_size);
    if (len > 24.0) velocity *= 24.0 / len;
    vec3 sum = c;
    for (int i = 1; i < 8; ++i) sum += fetch(uv - velocity * (float(i) / 7.0));
    c = sum / 8.0;
  }
#endif
#if AO
  c *= texture(u_ao, uv).r;
#endif
#if BLOOM
  c += u_bloom_intensity * min(texture(u_bloom, uv).rgb, vec3(60000.0));
#endif
#if HALO
  for (int i = 0; i < u_light_count; ++i) {
    vec4 clip = u_view_proj * vec4(lights[i].position.xyz, 1.0);
    if (clip.w <= 1e-3) continue;
    vec3 ndc = clip.xyz / clip.w;
    vec2 luv = ndc.xy * 0.5 + 0.5;
    if (any(lessThan(luv, vec2(0.0))) || any(greaterThan(luv, vec2(1.0)))) continue;
    if (ndc.z * 0.5 + 0.5 > texture(u_depth, luv).r) continue;  // hidden
    float r = length((uv - luv) * u_size) / u_halo_radius_px;
    c += min(lights[i].color.rgb, vec3(60000.0)) * (u_halo_intensity / (1.0 + r * r * r));
  }
#endif
#if HDR
  c = vec3(1.0) - exp(-u_exposure * max(c, vec3(0.0)));
#endif
  o_color = vec4(clamp(c, 0.0, 1.0), 1.0);
}
)glsl";

}  // namespace frameplan::render::shaders
