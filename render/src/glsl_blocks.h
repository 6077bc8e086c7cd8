// GLSL text that several of the renderer's shaders share (private to render/src/), as macros
// of string literals so each shader splices them in by literal concatenation and stays one
// compile-time string: the `Frame` uniform block every pass reads (binding 0, filled by
// renderer.cpp's FrameBlock) and the instanced vertex attributes of the scene geometry
// (shadow_technique.h documents the layout for techniques).
#pragma once

#define FRAMEPLAN_GLSL_FRAME_BLOCK             \
  "layout(std140, binding = 0) uniform Frame {\n" \
  "  mat4 view_proj;\n"                        \
  "  vec4 eye;\n"                              \
  "} frame;\n"

#define FRAMEPLAN_GLSL_INSTANCE_ATTRIBUTES     \
  "layout(location = 0) in vec3 a_position;\n" \
  "layout(location = 1) in vec3 a_normal;\n"   \
  "layout(location = 2) in vec4 a_model0;\n"   \
  "layout(location = 3) in vec4 a_model1;\n"   \
  "layout(location = 4) in vec4 a_model2;\n"   \
  "layout(location = 5) in vec4 a_model3;\n"   \
  "layout(location = 6) in vec4 a_albedo;\n"

// The distance-map lookup of shadow_technique.h's kDistanceMap mark: the light's views
// (up to six square perspective views from the light, layers of one R32F array texture at
// unit 1), how a direction from the light finds its view, and the stored distance there.
// A direction no view covers holds no caster. render/src/shadows/distance_map.h fills the
// uniforms (DistanceLookupUniforms).
#define FRAMEPLAN_GLSL_SHADOW_LOOKUP                                                      \
  "layout(binding = 1) uniform sampler2DArray u_shadow_map;\n"                            \
  "uniform mat4 u_shadow_view_proj[6];\n"                                                 \
  "uniform int u_shadow_face_layer[6];\n"                                                 \
  "uniform int u_shadow_single;\n"                                                        \
  "bool shadow_locate(vec3 light, vec3 dir, out int layer, out vec2 uv) {\n"              \
  "  layer = 0;\n"                                                                        \
  "  uv = vec2(0.0);\n"                                                                   \
  "  if (u_shadow_single == 0) {\n"                                                       \
  "    vec3 a = abs(dir);\n"                                                              \
  "    int face = (a.x >= a.y && a.x >= a.z) ? (dir.x >= 0.0 ? 0 : 1)\n"                  \
  "             : (a.y >= a.z) ? (dir.y >= 0.0 ? 2 : 3) : (dir.z >= 0.0 ? 4 : 5);\n"      \
  "    layer = u_shadow_face_layer[face];\n"                                              \
  "    if (layer < 0) return false;\n"                                                    \
  "  }\n"                                                                                 \
  "  vec4 clip = u_shadow_view_proj[layer] * vec4(light + dir, 1.0);\n"                   \
  "  if (clip.w <= 0.0) return false;\n"                                                  \
  "  uv = clip.xy / clip.w * 0.5 + 0.5;\n"                                                \
  "  return all(greaterThanEqual(uv, vec2(0.0))) && all(lessThanEqual(uv, vec2(1.0)));\n" \
  "}\n"                                                                                   \
  "float shadow_stored(int layer, vec2 uv) {\n"                                           \
  "  if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) return 1e30;\n" \
  "  return texture(u_shadow_map, vec3(uv, float(layer))).r;\n"                           \
  "}\n"                                                                                   \
  "bool shadow_map_shadows(vec3 light, vec3 world, float bias) {\n"                       \
  "  int layer;\n"                                                                        \
  "  vec2 uv;\n"                                                                          \
  "  if (!shadow_locate(light, world - light, layer, uv)) return false;\n"                \
  "  return length(world - light) > shadow_stored(layer, uv) + bias;\n"                   \
  "}\n"
