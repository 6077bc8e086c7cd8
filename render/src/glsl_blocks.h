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
