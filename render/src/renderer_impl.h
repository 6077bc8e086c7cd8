// The renderer's state (renderer.h: Renderer::Impl), shared by the files that build it
// (renderer_setup.cpp: targets, programs, geometry, the groupings' resources), draw a frame
// with it (renderer_frame.cpp) and answer the public interface (renderer.cpp). Private to
// render/src.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <glm/gtc/type_ptr.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "distance_lookup.h"
#include "frameplan/render/edge_adjacency.h"
#include "frameplan/render/renderer.h"
#include "gl_functions.h"
#include "gl_program.h"
#include "post/post_chain.h"
#include "post/post_shaders.h"
#include "post/ssao.h"
#include "reflection/reflection_stage.h"
#include "shaders.h"
#include "shading/grouping_plan.h"
#include "shading/shading_shaders.h"
#include "shading/shading_stage.h"
#include "shadows/gl_util.h"

namespace frameplan::render {
namespace renderer_detail {

using Clock = std::chrono::steady_clock;

inline double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

constexpr float kAmbient = 0.12f;
constexpr std::int64_t kRoomTriangles = 12;
// Shading groupings: the one directional light (towards it) and its colour.
inline const glm::vec3 kDirectionalTowards = glm::normalize(glm::vec3(0.3f, 1.0f, 0.2f));
constexpr float kDirectionalColor = 0.30f;
// Screen-space ambient occlusion: radius in world units and strength.
constexpr float kSsaoRadius = 2.5f;
constexpr float kSsaoStrength = 1.0f;

// Multiplies the bound target by the ambient occlusion texture at unit 0 (blend
// DST_COLOR, ZERO): shading high darkens the base pass before the lights add.
constexpr const char* kMultiplyFragment = R"glsl(
#version 450 core
layout(binding = 0) uniform sampler2D u_ao;
out vec4 o_color;
void main() {
  o_color = vec4(vec3(texelFetch(u_ao, ivec2(gl_FragCoord.xy), 0).r), 1.0);
}
)glsl";

struct Vertex {
  float position[3];
  float normal[3];
};
static_assert(sizeof(Vertex) == 24);

// Per instance: world_from_object (column-major mat4) then albedo (rgba): 80 bytes.
struct InstanceData {
  float world_from_object[16];
  float albedo[4];
};
static_assert(sizeof(InstanceData) == 80);

// The Frame uniform block (std140): 80 bytes.
struct FrameBlock {
  float view_proj[16];
  float eye[4];
};
static_assert(sizeof(FrameBlock) == 80);

inline Mesh make_room(float room_size) {
  Mesh room;
  room.name = "room";
  const float h = 0.5f * room_size;
  // Each wall: its inward normal and two in-plane axes.
  const glm::vec3 normals[6] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  for (const glm::vec3& n : normals) {
    const glm::vec3 a = std::fabs(n.y) > 0.5f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    const glm::vec3 b = glm::cross(n, a);
    const glm::vec3 centre = -n * h;
    const auto base = static_cast<std::uint32_t>(room.positions.size());
    room.positions.push_back(centre - a * h - b * h);
    room.positions.push_back(centre + a * h - b * h);
    room.positions.push_back(centre + a * h + b * h);
    room.positions.push_back(centre - a * h + b * h);
    for (int k = 0; k < 4; ++k) room.normals.push_back(n);
    std::array<std::uint32_t, 3> t0{base, base + 1, base + 2};
    std::array<std::uint32_t, 3> t1{base, base + 2, base + 3};
    const glm::vec3 face = glm::cross(room.positions[base + 1] - room.positions[base],
                                      room.positions[base + 2] - room.positions[base]);
    if (glm::dot(face, n) < 0) {  // counter-clockwise seen from inside the room
      std::swap(t0[1], t0[2]);
      std::swap(t1[1], t1[2]);
    }
    room.triangles.push_back(t0);
    room.triangles.push_back(t1);
  }
  return room;
}

// With pass timing, the GL work since the last mark finished and timed: its milliseconds,
// and the mark moved on; 0 without.
struct PassClock {
  const gl::Functions& gl;
  bool on;
  Clock::time_point mark;
  double lap() {
    if (!on) return 0.0;
    gl.Finish();
    const Clock::time_point now = Clock::now();
    const double ms = ms_between(mark, now);
    mark = now;
    return ms;
  }
};

}  // namespace renderer_detail

using namespace renderer_detail;

struct Renderer::Impl {
  Platform& platform;
  const gl::Functions& gl;
  RendererOptions options;
  int width;
  int height;
  Mesh mesh;
  Mesh room;
  EdgeAdjacency adjacency;
  SceneScript script;
  bool mesh_closed;
  std::int64_t pass_triangles = 0;
  int pass_draws = 0;

  GLuint fbo = 0, color_rb = 0, depth_rb = 0;
  GLuint mesh_vao = 0, mesh_vbo = 0, mesh_ibo = 0, mesh_instances = 0;
  GLuint room_vao = 0, room_vbo = 0, room_ibo = 0, room_instance = 0;
  GLsizei mesh_index_count = 0, room_index_count = 0;
  GLsizei instance_count = 0;
  GLuint frame_ubo = 0;
  // One lit program per way of honouring a shadow mark (shaders.h).
  struct LitProgram {
    GLuint program = 0;
    GLint light_position = -1, light_color = -1, light_range = -1, shadow_bias = -1;
    GLint light_baked = -1;           // groupings with a light map
    DistanceLookupUniforms distance;  // lit_distance only
  };
  GLuint ambient_program = 0;
  LitProgram lit_plain, lit_distance;
  const LitProgram* lit = &lit_plain;  // the one the current light pass uses
  GLint u_ambient = -1;
  std::vector<GLuint> queries;  // 0: ambient, 1 + i: light i
  std::vector<PointLight> lights;
  std::vector<std::uint8_t> readback;
  ShadowTechnique* technique = nullptr;
  const Renderer::FrameOverrides* overrides = nullptr;  // timelines (measure/timeline.h)

  // Quality groupings (renderer.h): built only for the subsystems the spec names.
  GroupingPlan plan;
  GroupingCounters resources;
  GLuint color_tex = 0, depth_tex = 0;  // the scene target as textures, when sampled
  GLuint empty_vao = 0;                 // full-screen passes
  GLuint occluder_ssbo = 0, lights_ssbo = 0, multiply_program = 0;
  int occluder_count = 0;
  GLint u_dir_direction = -1, u_dir_color = -1;
  std::vector<glm::vec4> occluders;  // object spheres (light map, local occlusion)
  std::function<void(const Renderer::ExtraDrawContext&)> extra_draw;
  std::vector<int> selected;      // illumination low: the lights shaded this frame
  std::vector<float> light_data;  // lights storage buffer staging, 8 floats a light
  std::unique_ptr<ShadingStage> shading;
  std::unique_ptr<SsaoPass> ssao;
  std::unique_ptr<ReflectionStage> reflection;
  std::unique_ptr<PostChain> post;

  Impl(Platform& p, const scene::SceneSpec& spec, const Mesh& source, const RendererOptions& o);

  ~Impl() {
    try {
      platform.make_current();  // the GL objects are this context's
    } catch (const PlatformError&) {
      return;  // the context is gone with its objects
    }
    destroy();
  }

  static std::string hex(unsigned value) {
    char text[16];
    std::snprintf(text, sizeof text, "%04x", value);
    return text;
  }

  void create_target();

  void create_programs();

  // Shading and/or illumination: the base and lit programs of shading_shaders.h.
  void create_grouped_programs();

  // The groupings' resources (after the geometry: the reflection draws the scene).
  void create_groupings();

  // The lights of this frame into the lights storage buffer (no allocation).
  void upload_lights();

  void upload(const Mesh& m, const std::vector<InstanceData>& instances, GLuint& vao, GLuint& vbo,
              GLuint& ibo, GLuint& instance_buffer, GLsizei& index_count);

  // The objects' instance data as the mesh VAO reads it.
  std::vector<InstanceData> object_instances() const;

  void create_geometry();

  void destroy();

  void move_objects(std::span<const glm::mat4> world_from_object);

  ShadowSetup shadow_setup() const {
    ShadowSetup s;
    s.gl = &gl;
    s.geometry.mesh = &mesh;
    s.geometry.adjacency = &adjacency;
    s.geometry.objects = std::span<const ObjectInstance>(script.objects());
    s.geometry.mesh_vao = mesh_vao;
    s.geometry.mesh_index_count = mesh_index_count;
    s.geometry.room_vao = room_vao;
    s.geometry.room_index_count = room_index_count;
    s.geometry.frame_ubo = frame_ubo;
    s.target_framebuffer = fbo;
    s.width = width;
    s.height = height;
    s.light_count = static_cast<int>(lights.size());
    s.room_size = script.room_size();
    return s;
  }

  void check(const char* pass) {
    if (!options.check_errors) return;
    const GLenum error = gl.GetError();
    if (error != GL_NO_ERROR) {
      throw std::runtime_error(std::string("renderer: GL error 0x") + hex(error) + " in the " +
                               pass + " pass");
    }
  }

  // Objects first, then the room behind them: in the ambient pass the early depth test
  // then rejects the wall pixels the objects cover.
  void draw_scene();

  // The state every additive pass starts from.
  void set_lit_state(const ShadowMark& mark);

  void full_screen_state();

  void render(std::int64_t frame, FrameStats& stats);
  // render()'s steps (renderer_frame.cpp).
  void reset_stats(std::int64_t frame, FrameStats& stats);
  CameraState begin_frame(std::int64_t frame);
  void ambient_pass(const CameraState& camera, FrameStats& stats);
  std::size_t light_passes(const ShadowFrame& shadow_frame, const CameraState& camera,
                           FrameStats& stats, PassClock& clock);
  void reflection_pass(FrameStats& stats, PassClock& clock);
  void extra_pass(const glm::mat4& view_proj, const CameraState& camera, FrameStats& stats,
                  PassClock& clock);
  void post_pass(std::int64_t frame, const CameraState& camera, const glm::mat4& view_proj,
                 FrameStats& stats, PassClock& clock);
  void read_counters(std::size_t shaded, FrameStats& stats);

  // RGBA floats of `target`, upright.
  std::vector<float> read_floats(GLuint target);

  Image read();
};

}  // namespace frameplan::render
