// The post-processing groupings and the HDR tone map as GL passes (private to
// render/src/; post/post_settings.h and shading/shading_settings.h say what each does).
// Everything is made in the constructor: the output target (RGBA8, or RGBA32F for
// ShadingSettings::float_output), for post the two half-resolution RGBA16F bloom targets
// and the displacement map, and the programs.
#pragma once

#include <memory>

#include <glm/mat4x4.hpp>

#include "../gl_functions.h"
#include "../shading/grouping_plan.h"
#include "frameplan/render/post/post_settings.h"
#include "ssao.h"

namespace frameplan::render {

struct PostFrame {
  glm::mat4 view_proj{1.0f};
  glm::mat4 prev_view_proj{1.0f};
  glm::mat4 projection{1.0f};
  float near_plane = 0.1f;
  float far_plane = 200.0f;
  float focus_distance = 20.0f;
  int light_count = 0;  // in the lights storage buffer (binding 2), for halos
};

class PostChain {
 public:
  // `ssao` (not owned) is used when the post level has ambient occlusion.
  PostChain(const gl::Functions& gl, const GroupingPlan& plan, const PostSettings& post,
            float exposure, bool float_output, int width, int height, GLuint scene_color,
            GLuint scene_depth, GLuint empty_vao, SsaoPass* ssao);
  ~PostChain();
  PostChain(const PostChain&) = delete;
  PostChain& operator=(const PostChain&) = delete;

  // Runs the passes into the output target; returns how many passes it drew.
  int run(const PostFrame& frame);
  GLuint output_fbo() const { return output_.fbo; }
  bool float_output() const { return float_output_; }
  int post_targets() const;          // what post itself allocated (0 without post)
  int programs() const;
  std::int64_t bytes() const;        // of every target it allocated

 private:
  const gl::Functions& gl_;
  GroupingPlan plan_;
  PostSettings settings_;
  float exposure_;
  bool float_output_;
  int width_, height_;
  GLuint scene_color_, scene_depth_, vao_;
  SsaoPass* ssao_;
  ColorTarget output_, bloom_a_, bloom_b_;
  GLuint displacement_ = 0;
  GLuint bright_ = 0, blur_ = 0, composite_ = 0;
  struct {
    GLint texel = -1, size = -1, near_plane = -1, far_plane = -1, bloom = -1, displace = -1,
          focus = -1, aperture = -1, max_blur = -1, view_proj = -1, inv_view_proj = -1,
          prev_view_proj = -1, halo = -1, halo_radius = -1, light_count = -1, exposure = -1;
  } u_;
  GLint u_bright_texel_ = -1, u_threshold_ = -1, u_blur_texel_ = -1, u_direction_ = -1;
};

}  // namespace frameplan::render
