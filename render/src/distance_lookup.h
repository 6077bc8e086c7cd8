// The uniforms of FRAMEPLAN_GLSL_SHADOW_LOOKUP (glsl_blocks.h) in one program, and how a
// DistanceViews (shadow_technique.h) fills them. Private to render/src/: the renderer's
// lit passes, the shadow techniques' screen tests and the accuracy probe share it.
#pragma once

#include <glm/gtc/type_ptr.hpp>

#include "frameplan/render/shadow_technique.h"
#include "gl_functions.h"

namespace frameplan::render {

struct DistanceLookupUniforms {
  GLint view_proj = -1, face_layer = -1, single = -1;

  void locate(const gl::Functions& gl, GLuint program) {
    view_proj = gl.GetUniformLocation(program, "u_shadow_view_proj");
    face_layer = gl.GetUniformLocation(program, "u_shadow_face_layer");
    single = gl.GetUniformLocation(program, "u_shadow_single");
  }

  // With the program bound: the views' uniforms, and their texture at kShadowTextureUnit.
  void set(const gl::Functions& gl, const DistanceViews& views) const {
    const int layers = views.layers > 0 ? views.layers : 1;
    gl.UniformMatrix4fv(view_proj, layers, GL_FALSE, glm::value_ptr(views.view_proj[0]));
    gl.Uniform1iv(face_layer, 6, views.face_layer);
    gl.Uniform1i(single, views.single ? 1 : 0);
    gl.ActiveTexture(GL_TEXTURE0 + kShadowTextureUnit);
    gl.BindTexture(GL_TEXTURE_2D_ARRAY, views.texture);
    gl.ActiveTexture(GL_TEXTURE0);
  }
};

}  // namespace frameplan::render
