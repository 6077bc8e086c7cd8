// The renderer's GLSL (4.50 core), as C++ raw strings. Both passes share one vertex
// shader with `invariant gl_Position`, so the additive passes' depth EQUAL test meets the
// ambient pass's depth exactly.
#pragma once

#include "glsl_blocks.h"

namespace frameplan::render::shaders {

// Attribute layout (shadow_technique.h documents it for techniques): 0 position,
// 1 normal, 2..5 world_from_object columns (per instance), 6 albedo (per instance).
// Uniform block `Frame` at binding 0: view_proj, eye.
inline constexpr const char* kSceneVertex = R"glsl(
#version 450 core
)glsl" FRAMEPLAN_GLSL_FRAME_BLOCK FRAMEPLAN_GLSL_INSTANCE_ATTRIBUTES R"glsl(
out vec3 v_world;
out vec3 v_normal;
flat out vec3 v_albedo;
invariant gl_Position;
void main() {
  mat4 model = mat4(a_model0, a_model1, a_model2, a_model3);
  vec4 world = model * vec4(a_position, 1.0);
  v_world = world.xyz;
  v_normal = mat3(model) * a_normal;
  v_albedo = a_albedo.rgb;
  gl_Position = frame.view_proj * world;
}
)glsl";

inline constexpr const char* kAmbientFragment = R"glsl(
#version 450 core
in vec3 v_world;
in vec3 v_normal;
flat in vec3 v_albedo;
uniform vec3 u_ambient;
out vec4 o_color;
void main() {
  o_color = vec4(v_albedo * u_ambient, 1.0);
}
)glsl";

// One point light, Lambert + Blinn-Phong, attenuation 1 / (1 + (d / range)^2). Compiled
// twice: after kLitPlainHeader (lit everywhere; a stencil mark is fixed-function) and
// after kLitDistanceHeader (the light's distance map at unit 1, shadow_technique.h
// kDistanceMap). Two programs rather than a uniform branch, because llvmpipe runs
// both sides of a branch with a lane mask, texture fetch included.
inline constexpr const char* kLitPlainHeader = "#version 450 core\n#define SHADOW_DISTANCE 0\n";
inline constexpr const char* kLitDistanceHeader = "#version 450 core\n#define SHADOW_DISTANCE 1\n";
inline constexpr const char* kLitFragmentBody = FRAMEPLAN_GLSL_FRAME_BLOCK R"glsl(
in vec3 v_world;
in vec3 v_normal;
flat in vec3 v_albedo;
uniform vec3 u_light_position;
uniform vec3 u_light_color;
uniform float u_light_range;
#if SHADOW_DISTANCE
uniform float u_shadow_bias;
)glsl" FRAMEPLAN_GLSL_SHADOW_LOOKUP R"glsl(
#endif
out vec4 o_color;
void main() {
  // The triangle's own normal, turned to the viewer: a triangle facing away from the
  // light gets none of it, whatever its interpolated normal says (the shadow terminator:
  // a closed mesh's far side lies in its own shadow, and the shadow algorithms and the
  // ray-cast reference shadow it).
  vec3 g = cross(dFdx(v_world), dFdy(v_world));
  if (dot(g, frame.eye.xyz - v_world) < 0.0) g = -g;
  vec3 to_light = u_light_position - v_world;
  float d = length(to_light);
  vec3 l = to_light / max(d, 1e-4);
#if SHADOW_DISTANCE
  if (shadow_map_shadows(u_light_position, v_world, u_shadow_bias)) discard;
#endif
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  float ndl = dot(g, l) > 0.0 ? max(dot(n, l), 0.0) : 0.0;
  vec3 v = normalize(frame.eye.xyz - v_world);
  vec3 h = normalize(l + v);
  // (n.h)^32 by five squarings: llvmpipe's pow is an exp2/log2 pair per lane.
  float s = max(dot(n, h), 0.0);
  s *= s; s *= s; s *= s; s *= s; s *= s;
  float specular = ndl > 0.0 ? 0.25 * s : 0.0;
  float q = d / u_light_range;
  float attenuation = 1.0 / (1.0 + q * q);
  o_color = vec4(u_light_color * attenuation * (v_albedo * ndl + vec3(specular)), 1.0);
}
)glsl";

}  // namespace frameplan::render::shaders
