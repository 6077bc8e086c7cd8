// GL helpers shared by the shadow algorithms (private to render/src/shadows/).
#pragma once

#include "../glsl_blocks.h"

#include <cstdint>

#include "../gl_functions.h"
#include "../gl_program.h"
#include "frameplan/render/shadow_technique.h"

namespace frameplan::render::shadows {

// Compiles and links; throws std::runtime_error naming `name` with the log.
using render::build_program;

// Six R32F layers of `size`^2 texels, nearest filtering, clamped: the texture of a
// kDistanceMap mark (shadow_technique.h DistanceViews).
GLuint make_distance_array_texture(const gl::Functions& gl, int size);

// Draws the renderer's scene as its passes do (objects instanced, open meshes unculled,
// then the room), with whatever program is bound.
void draw_scene(const gl::Functions& gl, const ShadowGeometry& geometry);
// Only the casters (every instance of the mesh), culling off.
void draw_casters(const gl::Functions& gl, const ShadowGeometry& geometry);

// Position-only geometry (vec4 at attribute 0) through the Frame block's view_proj.
inline constexpr const char* kPositionVertex = R"glsl(
#version 450 core
)glsl" FRAMEPLAN_GLSL_FRAME_BLOCK R"glsl(
layout(location = 0) in vec4 a_position;
void main() { gl_Position = frame.view_proj * a_position; }
)glsl";

inline constexpr const char* kEmptyFragment = R"glsl(
#version 450 core
out vec4 o_color;
void main() { o_color = vec4(0.0); }
)glsl";

// A full-screen triangle from gl_VertexID (no attributes).
inline constexpr const char* kFullscreenVertex = R"glsl(
#version 450 core
void main() {
  vec2 p = vec2((gl_VertexID & 1) * 4.0 - 1.0, (gl_VertexID >> 1) * 4.0 - 1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}
)glsl";

}  // namespace frameplan::render::shadows
