// GLSL (4.50 core) of the reflection groupings (private to render/src/).
#pragma once

#include "../glsl_blocks.h"

namespace frameplan::render::shaders {

// Cube faces (GPU, low and high): the scene through the grouped vertex shader
// (shading_shaders.h kGroupedVertex, a face's Frame block at binding 0), lit by every
// light in the storage buffer at binding 2: ambient + Lambert x attenuation.
inline constexpr const char* kEnvFragment = FRAMEPLAN_GLSL_FRAME_BLOCK R"glsl(
in vec3 v_world;
in vec3 v_normal;
flat in vec3 v_albedo;
flat in float v_is_object;
uniform vec3 u_ambient;
uniform int u_light_count;
struct Light { vec4 position; vec4 color; };  // position.w: range
layout(std430, binding = 2) readonly buffer Lights { Light lights[]; };
out vec4 o_color;
void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 c = v_albedo * u_ambient;
  for (int i = 0; i < u_light_count; ++i) {
    vec3 to_light = lights[i].position.xyz - v_world;
    float d = length(to_light);
    float ndl = max(dot(n, to_light / max(d, 1e-4)), 0.0);
    float q = d / lights[i].position.w;
    c += v_albedo * lights[i].color.rgb * ndl / (1.0 + q * q);
  }
  o_color = vec4(clamp(c, 0.0, 1.0), 1.0);
}
)glsl";

// The reflective sphere: unit sphere positions at attribute 0 (the normal is the
// position), placed by u_sphere (centre, radius).
inline constexpr const char* kSphereVertex = R"glsl(
#version 450 core
)glsl" FRAMEPLAN_GLSL_FRAME_BLOCK R"glsl(
layout(location = 0) in vec3 a_position;
uniform vec4 u_sphere;
out vec3 v_world;
out vec3 v_normal;
void main() {
  v_normal = a_position;
  v_world = u_sphere.xyz + a_position * u_sphere.w;
  gl_Position = frame.view_proj * vec4(v_world, 1.0);
}
)glsl";

// Defines: REFRACTION (high: refraction with dispersion, Schlick Fresnel between it and
// the reflection); else plain environment mapping with a constant reflectance.
// Unit 6: the environment cube map.
inline constexpr const char* kSphereFragment = FRAMEPLAN_GLSL_FRAME_BLOCK R"glsl(
in vec3 v_world;
in vec3 v_normal;
layout(binding = 6) uniform samplerCube u_env;
uniform vec3 u_eta;  // 1 / refraction index per channel (r, g, b)
out vec4 o_color;
void main() {
  vec3 n = normalize(v_normal);
  vec3 i = normalize(v_world - frame.eye.xyz);
  if (dot(n, i) > 0.0) n = -n;  // the camera inside the sphere sees its inner side
  vec3 reflected = texture(u_env, reflect(i, n)).rgb;
#if REFRACTION
  vec3 refracted;
  vec3 rr = refract(i, n, u_eta.r);
  vec3 rg = refract(i, n, u_eta.g);
  vec3 rb = refract(i, n, u_eta.b);
  refracted.r = texture(u_env, dot(rr, rr) > 0.0 ? rr : reflect(i, n)).r;
  refracted.g = texture(u_env, dot(rg, rg) > 0.0 ? rg : reflect(i, n)).g;
  refracted.b = texture(u_env, dot(rb, rb) > 0.0 ? rb : reflect(i, n)).b;
  float f0 = (1.0 - u_eta.g) / (1.0 + u_eta.g);
  f0 *= f0;
  float cos_i = clamp(-dot(i, n), 0.0, 1.0);
  float m = 1.0 - cos_i;
  float fresnel = f0 + (1.0 - f0) * m * m * m * m * m;
  vec3 c = mix(refracted * vec3(0.92, 0.96, 1.0), reflected, fresnel);
#else
  vec3 c = reflected * 0.85;
#endif
  o_color = vec4(c, 1.0);
}
)glsl";

}  // namespace frameplan::render::shaders
