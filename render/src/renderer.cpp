#include "frameplan/render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/gtc/type_ptr.hpp>

#include "frameplan/render/edge_adjacency.h"
#include "distance_lookup.h"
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
namespace {

using Clock = std::chrono::steady_clock;

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

constexpr float kAmbient = 0.12f;
constexpr std::int64_t kRoomTriangles = 12;
// Shading groupings: the one directional light (towards it) and its colour.
const glm::vec3 kDirectionalTowards = glm::normalize(glm::vec3(0.3f, 1.0f, 0.2f));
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

Mesh make_room(float room_size) {
  Mesh room;
  room.name = "room";
  const float h = 0.5f * room_size;
  // Each wall: its inward normal and two in-plane axes.
  const glm::vec3 normals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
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

}  // namespace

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
    GLint light_baked = -1;  // groupings with a light map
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
  std::vector<glm::vec4> occluders;     // object spheres (light map, local occlusion)
  std::function<void(const Renderer::ExtraDrawContext&)> extra_draw;
  std::vector<int> selected;            // illumination low: the lights shaded this frame
  std::vector<float> light_data;        // lights storage buffer staging, 8 floats a light
  std::unique_ptr<ShadingStage> shading;
  std::unique_ptr<SsaoPass> ssao;
  std::unique_ptr<ReflectionStage> reflection;
  std::unique_ptr<PostChain> post;

  Impl(Platform& p, const scene::SceneSpec& spec, const Mesh& source, const RendererOptions& o)
      : platform(p),
        gl(p.gl()),
        options(o),
        width(spec.width),
        height(spec.height),
        mesh(source),
        room(make_room(static_cast<float>(spec.room_size))),
        script(spec),
        plan(make_grouping_plan(spec)) {
    options.shading.validate();
    options.illumination.validate();
    options.reflection.validate();
    options.post.validate();
    fit_mesh_to_room(mesh, static_cast<float>(spec.room_size));
    adjacency = build_edge_adjacency(mesh);
    mesh_closed = adjacency.closed_and_oriented();
    lights.resize(static_cast<std::size_t>(script.light_count()));
    platform.make_current();
    try {
      create_target();
      create_programs();
      create_geometry();
      create_groupings();
      queries.resize(1 + lights.size());
      gl.GenQueries(static_cast<GLsizei>(queries.size()), queries.data());
      readback.resize(static_cast<std::size_t>(width) * height * 4);
      const GLenum error = gl.GetError();
      if (error != GL_NO_ERROR) {
        throw std::runtime_error("renderer: GL error 0x" + hex(error) + " while building the scene");
      }
    } catch (...) {
      destroy();
      throw;
    }
    const std::int64_t instances = static_cast<std::int64_t>(script.objects().size());
    pass_triangles = kRoomTriangles + (instances > 0 ? instances * mesh.triangle_count() : 0);
    pass_draws = 1 + (instances > 0 ? 1 : 0);
  }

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

  void create_target() {
    gl.GenFramebuffers(1, &fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    if (plan.scene_textures()) {
      // Sampled by SSAO, post-processing or the tone map: colour and depth as textures.
      const GLenum color_format = plan.hdr() ? GL_RGBA16F : GL_RGBA8;
      gl.GenTextures(1, &color_tex);
      gl.BindTexture(GL_TEXTURE_2D, color_tex);
      gl.TexStorage2D(GL_TEXTURE_2D, 1, color_format, width, height);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      gl.GenTextures(1, &depth_tex);
      gl.BindTexture(GL_TEXTURE_2D, depth_tex);
      gl.TexStorage2D(GL_TEXTURE_2D, 1, GL_DEPTH24_STENCIL8, width, height);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      gl.BindTexture(GL_TEXTURE_2D, 0);
      gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color_tex, 0);
      gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_TEXTURE_2D, depth_tex,
                              0);
      const std::int64_t pixels = static_cast<std::int64_t>(width) * height;
      resources.render_target_bytes += pixels * (plan.hdr() ? 8 : 4) + pixels * 4;
      if (plan.hdr()) resources.hdr_targets_allocated = 1;
    } else {
      gl.GenRenderbuffers(1, &color_rb);
      gl.BindRenderbuffer(GL_RENDERBUFFER, color_rb);
      gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
      gl.GenRenderbuffers(1, &depth_rb);
      gl.BindRenderbuffer(GL_RENDERBUFFER, depth_rb);
      gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, width, height);
      gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb);
      gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                                 depth_rb);
    }
    const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error("renderer: the " + std::to_string(width) + "x" +
                               std::to_string(height) +
                               " RGBA8 + DEPTH24_STENCIL8 framebuffer is incomplete (status 0x" +
                               hex(status) + ")");
    }
    GLint depth_bits = 0, stencil_bits = 0;
    gl.GetFramebufferAttachmentParameteriv(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT,
                                           GL_FRAMEBUFFER_ATTACHMENT_DEPTH_SIZE, &depth_bits);
    gl.GetFramebufferAttachmentParameteriv(GL_FRAMEBUFFER, GL_STENCIL_ATTACHMENT,
                                           GL_FRAMEBUFFER_ATTACHMENT_STENCIL_SIZE, &stencil_bits);
    if (depth_bits < 24 || stencil_bits < 8) {
      throw std::runtime_error("renderer: the framebuffer has depth " + std::to_string(depth_bits) +
                               " and stencil " + std::to_string(stencil_bits) +
                               " bits, need 24 and 8");
    }
    const GLenum draw_buffer = GL_COLOR_ATTACHMENT0;
    gl.DrawBuffers(1, &draw_buffer);
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  }

  void create_programs() {
    if (plan.grouped_lighting()) {
      create_grouped_programs();
      return;
    }
    const GLuint vs = compile_shader(gl, GL_VERTEX_SHADER, shaders::kSceneVertex, "scene.vert");
    GLuint fragment[3] = {0, 0, 0};
    try {
      fragment[0] = compile_shader(gl, GL_FRAGMENT_SHADER, shaders::kAmbientFragment, "ambient.frag");
      fragment[1] = compile_shader(gl, GL_FRAGMENT_SHADER, shaders::kLitFragmentBody, "lit.frag",
                            shaders::kLitPlainHeader);
      fragment[2] = compile_shader(gl, GL_FRAGMENT_SHADER, shaders::kLitFragmentBody, "lit_distance.frag",
                            shaders::kLitDistanceHeader);
      ambient_program = link_program(gl, {vs, fragment[0]}, "ambient");
      lit_plain.program = link_program(gl, {vs, fragment[1]}, "lit");
      lit_distance.program = link_program(gl, {vs, fragment[2]}, "lit_distance");
    } catch (...) {
      gl.DeleteShader(vs);
      for (GLuint f : fragment) {
        if (f) gl.DeleteShader(f);
      }
      throw;
    }
    gl.DeleteShader(vs);
    for (GLuint f : fragment) gl.DeleteShader(f);
    u_ambient = gl.GetUniformLocation(ambient_program, "u_ambient");
    for (LitProgram* p : {&lit_plain, &lit_distance}) {
      p->light_position = gl.GetUniformLocation(p->program, "u_light_position");
      p->light_color = gl.GetUniformLocation(p->program, "u_light_color");
      p->light_range = gl.GetUniformLocation(p->program, "u_light_range");
      p->shadow_bias = gl.GetUniformLocation(p->program, "u_shadow_bias");
      p->distance.locate(gl, p->program);
    }
    gl.UseProgram(ambient_program);
    gl.Uniform3fv(u_ambient, 1, glm::value_ptr(glm::vec3(kAmbient)));
    gl.UseProgram(0);
  }

  // Shading and/or illumination: the base and lit programs of shading_shaders.h.
  void create_grouped_programs() {
    auto build = [&](bool lit, bool cube, const char* name) {
      const std::string header = shading_header(plan, lit, cube);
      const std::string vertex = header + shaders::kGroupedVertex;
      const std::string fragment = header + shaders::kSurfaceCommon +
                                   (lit ? shaders::kLitFragment : shaders::kBaseFragment);
      return shadows::build_program(gl, vertex.c_str(), fragment.c_str(), name);
    };
    ambient_program = build(false, false, "grouped base");
    lit_plain.program = build(true, false, "grouped lit");
    lit_distance.program = build(true, true, "grouped lit_distance");
    resources.programs += 3;
    const float room_half = 0.5f * script.room_size();
    const float intensity = plan.shading >= 0 ? options.shading.light_intensity : 1.0f;
    for (GLuint program : {ambient_program, lit_plain.program, lit_distance.program}) {
      gl.UseProgram(program);
      gl.Uniform1f(gl.GetUniformLocation(program, "u_room_half"), room_half);
      gl.Uniform1f(gl.GetUniformLocation(program, "u_fog_density"), options.shading.fog_density);
      gl.Uniform1f(gl.GetUniformLocation(program, "u_parallax_scale"), options.shading.parallax_scale);
      gl.Uniform1i(gl.GetUniformLocation(program, "u_parallax_max_steps"),
                   options.shading.parallax_max_steps);
    }
    u_ambient = gl.GetUniformLocation(ambient_program, "u_ambient");
    u_dir_direction = gl.GetUniformLocation(ambient_program, "u_dir_direction");
    u_dir_color = gl.GetUniformLocation(ambient_program, "u_dir_color");
    gl.UseProgram(ambient_program);
    gl.Uniform3fv(u_ambient, 1, glm::value_ptr(glm::vec3(kAmbient)));
    gl.Uniform3fv(u_dir_direction, 1, glm::value_ptr(kDirectionalTowards));
    gl.Uniform3fv(u_dir_color, 1, glm::value_ptr(glm::vec3(kDirectionalColor * intensity)));
    for (LitProgram* p : {&lit_plain, &lit_distance}) {
      p->light_position = gl.GetUniformLocation(p->program, "u_light_position");
      p->light_color = gl.GetUniformLocation(p->program, "u_light_color");
      p->light_range = gl.GetUniformLocation(p->program, "u_light_range");
      p->shadow_bias = gl.GetUniformLocation(p->program, "u_shadow_bias");
      p->distance.locate(gl, p->program);
      p->light_baked = gl.GetUniformLocation(p->program, "u_light_baked");
    }
    gl.UseProgram(0);
  }

  // The groupings' resources (after the geometry: the reflection draws the scene).
  void create_groupings() {
    if (!plan.any()) return;
    gl.GenVertexArrays(1, &empty_vao);
    const std::size_t n = lights.size();
    // Occluder spheres: the objects' bounding spheres (lighting/illumination.h).
    const float radius = script.object_radius() * options.illumination.occluder_scale;
    for (const ObjectInstance& o : script.objects()) {
      occluders.emplace_back(glm::vec3(o.world_from_object[3]), radius);
    }
    if (plan.illumination == 1) {
      occluder_count = std::min<int>(static_cast<int>(occluders.size()),
                                     options.illumination.max_occluders);
      gl.GenBuffers(1, &occluder_ssbo);
      gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, occluder_ssbo);
      gl.BufferData(GL_SHADER_STORAGE_BUFFER,
                    static_cast<GLsizeiptr>(std::max(occluder_count, 1) * sizeof(glm::vec4)),
                    occluders.empty() ? nullptr : occluders.data(), GL_STATIC_DRAW);
      gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
      for (GLuint program : {lit_plain.program, lit_distance.program}) {
        gl.UseProgram(program);
        gl.Uniform1i(gl.GetUniformLocation(program, "u_occluder_count"), occluder_count);
      }
      gl.UseProgram(0);
    }
    if (plan.illumination == 0) selected.assign(n, 0);
    if (plan.shading >= 0) {
      script.lights(0, lights);
      std::vector<PointLight> static_lights;
      for (PointLight l : lights) {
        if (l.dynamic) continue;
        l.color *= options.shading.light_intensity;
        static_lights.push_back(l);
      }
      shading = std::make_unique<ShadingStage>(gl, plan, options.shading, script.room_size(),
                                               static_lights, occluders);
      resources.textures += shading->textures();
    }
    if (plan.ssao()) {
      ssao = std::make_unique<SsaoPass>(gl, width, height, depth_tex, empty_vao);
      resources.programs += 1;
      resources.render_target_bytes += ssao->bytes();
    }
    if (plan.scene_ssao()) {
      multiply_program = shadows::build_program(gl, shadows::kFullscreenVertex, kMultiplyFragment,
                                                "ambient occlusion multiply");
      resources.programs += 1;
    }
    if (plan.reflection == 0 || plan.reflection == 2 || plan.post >= 2) {
      light_data.assign(std::max<std::size_t>(n, 1) * 8, 0.0f);
      gl.GenBuffers(1, &lights_ssbo);
      gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, lights_ssbo);
      gl.BufferData(GL_SHADER_STORAGE_BUFFER,
                    static_cast<GLsizeiptr>(light_data.size() * sizeof(float)), nullptr,
                    GL_DYNAMIC_DRAW);
      gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    }
    if (plan.reflection >= 0) {
      script.lights(0, lights);
      upload_lights();
      const CameraState camera = script.camera(0);
      const glm::vec3 forward = camera.target - camera.position;
      glm::vec3 right = glm::cross(forward, glm::vec3(0.0f, 1.0f, 0.0f));
      right = glm::length(right) > 1e-6f ? glm::normalize(right) : glm::vec3(1.0f, 0.0f, 0.0f);
      const float r =
          options.reflection.radius > 0 ? options.reflection.radius : 0.75f * script.object_radius();
      const glm::vec3 anchor = script.objects().empty()
                                   ? camera.target
                                   : glm::vec3(script.objects()[0].world_from_object[3]);
      // In front of the objects' plane (40% of the way to the camera), to the right: clear
      // of every object, so no cube face is rendered from inside one.
      const glm::vec3 centre = options.reflection.centre.value_or(
          anchor + (camera.position - anchor) * 0.4f + right * (1.6f * r));
      ReflectionScene rs;
      rs.geometry = shadow_setup().geometry;
      rs.room_size = script.room_size();
      rs.ambient = kAmbient;
      rs.lights_ssbo = lights_ssbo;
      reflection = std::make_unique<ReflectionStage>(gl, plan.reflection, options.reflection, rs,
                                                     centre, r, lights);
      resources.cube_maps_allocated = 1;
      resources.programs += reflection->programs();
      resources.render_target_bytes += reflection->bytes();
    }
    if (plan.output_target()) {
      post = std::make_unique<PostChain>(gl, plan, options.post, options.shading.exposure,
                                         options.shading.float_output, width, height, color_tex,
                                         depth_tex, empty_vao, ssao.get());
      resources.programs += post->programs();
      resources.post_targets_allocated = post->post_targets();
      resources.render_target_bytes += post->bytes();
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  }

  // The lights of this frame into the lights storage buffer (no allocation).
  void upload_lights() {
    if (lights_ssbo == 0) return;
    for (std::size_t i = 0; i < lights.size(); ++i) {
      float* d = light_data.data() + i * 8;
      d[0] = lights[i].position.x;
      d[1] = lights[i].position.y;
      d[2] = lights[i].position.z;
      d[3] = lights[i].range;
      d[4] = lights[i].color.r;
      d[5] = lights[i].color.g;
      d[6] = lights[i].color.b;
      d[7] = 1.0f;
    }
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, lights_ssbo);
    gl.BufferSubData(GL_SHADER_STORAGE_BUFFER, 0,
                     static_cast<GLsizeiptr>(lights.size() * 8 * sizeof(float)), light_data.data());
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
  }

  void upload(const Mesh& m, const std::vector<InstanceData>& instances, GLuint& vao,
              GLuint& vbo, GLuint& ibo, GLuint& instance_buffer, GLsizei& index_count) {
    std::vector<Vertex> vertices(m.positions.size());
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
      std::memcpy(vertices[i].position, glm::value_ptr(m.positions[i]), sizeof(float) * 3);
      std::memcpy(vertices[i].normal, glm::value_ptr(m.normals[i]), sizeof(float) * 3);
    }
    gl.GenVertexArrays(1, &vao);
    gl.BindVertexArray(vao);
    gl.GenBuffers(1, &vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(Vertex)),
                  vertices.data(), GL_STATIC_DRAW);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                           reinterpret_cast<const void*>(offsetof(Vertex, position)));
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                           reinterpret_cast<const void*>(offsetof(Vertex, normal)));
    gl.GenBuffers(1, &ibo);
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER,
                  static_cast<GLsizeiptr>(m.triangles.size() * sizeof(m.triangles[0])),
                  m.triangles.data(), GL_STATIC_DRAW);
    index_count = static_cast<GLsizei>(m.triangles.size() * 3);
    gl.GenBuffers(1, &instance_buffer);
    gl.BindBuffer(GL_ARRAY_BUFFER, instance_buffer);
    gl.BufferData(GL_ARRAY_BUFFER,
                  static_cast<GLsizeiptr>(std::max<std::size_t>(instances.size(), 1) *
                                          sizeof(InstanceData)),
                  instances.empty() ? nullptr : instances.data(), GL_STATIC_DRAW);
    for (GLuint column = 0; column < 4; ++column) {
      gl.EnableVertexAttribArray(2 + column);
      gl.VertexAttribPointer(2 + column, 4, GL_FLOAT, GL_FALSE, sizeof(InstanceData),
                             reinterpret_cast<const void*>(sizeof(float) * 4 * column));
      gl.VertexAttribDivisor(2 + column, 1);
    }
    gl.EnableVertexAttribArray(6);
    gl.VertexAttribPointer(6, 4, GL_FLOAT, GL_FALSE, sizeof(InstanceData),
                           reinterpret_cast<const void*>(offsetof(InstanceData, albedo)));
    gl.VertexAttribDivisor(6, 1);
    gl.BindVertexArray(0);
  }

  // The objects' instance data as the mesh VAO reads it.
  std::vector<InstanceData> object_instances() const {
    std::vector<InstanceData> instances;
    instances.reserve(script.objects().size());
    for (const ObjectInstance& o : script.objects()) {
      InstanceData d{};
      std::memcpy(d.world_from_object, glm::value_ptr(o.world_from_object), sizeof(float) * 16);
      d.albedo[0] = o.albedo.r;
      d.albedo[1] = o.albedo.g;
      d.albedo[2] = o.albedo.b;
      d.albedo[3] = 1.0f;
      instances.push_back(d);
    }
    return instances;
  }

  void create_geometry() {
    const std::vector<InstanceData> instances = object_instances();
    instance_count = static_cast<GLsizei>(instances.size());
    upload(mesh, instances, mesh_vao, mesh_vbo, mesh_ibo, mesh_instances, mesh_index_count);
    InstanceData room_data{};
    std::memcpy(room_data.world_from_object, glm::value_ptr(glm::mat4(1.0f)), sizeof(float) * 16);
    room_data.albedo[0] = 0.80f;
    room_data.albedo[1] = 0.78f;
    room_data.albedo[2] = 0.74f;
    room_data.albedo[3] = 0.0f;  // the room (the grouped shaders tell it from the objects)
    upload(room, {room_data}, room_vao, room_vbo, room_ibo, room_instance, room_index_count);
    gl.GenBuffers(1, &frame_ubo);
    gl.BindBuffer(GL_UNIFORM_BUFFER, frame_ubo);
    gl.BufferData(GL_UNIFORM_BUFFER, sizeof(FrameBlock), nullptr, GL_DYNAMIC_DRAW);
    gl.BindBuffer(GL_UNIFORM_BUFFER, 0);
  }

  void destroy() {
    post.reset();
    reflection.reset();
    ssao.reset();
    shading.reset();
    for (GLuint b : {occluder_ssbo, lights_ssbo}) {
      if (b) gl.DeleteBuffers(1, &b);
    }
    occluder_ssbo = lights_ssbo = 0;
    if (multiply_program) gl.DeleteProgram(multiply_program);
    if (empty_vao) gl.DeleteVertexArrays(1, &empty_vao);
    if (color_tex) gl.DeleteTextures(1, &color_tex);
    if (depth_tex) gl.DeleteTextures(1, &depth_tex);
    multiply_program = empty_vao = color_tex = depth_tex = 0;
    if (!queries.empty() && queries[0] != 0) {
      gl.DeleteQueries(static_cast<GLsizei>(queries.size()), queries.data());
    }
    const GLuint buffers[] = {mesh_vbo, mesh_ibo, mesh_instances, room_vbo,
                              room_ibo, room_instance, frame_ubo};
    for (GLuint b : buffers) {
      if (b) gl.DeleteBuffers(1, &b);
    }
    if (mesh_vao) gl.DeleteVertexArrays(1, &mesh_vao);
    if (room_vao) gl.DeleteVertexArrays(1, &room_vao);
    if (ambient_program) gl.DeleteProgram(ambient_program);
    if (lit_plain.program) gl.DeleteProgram(lit_plain.program);
    if (lit_distance.program) gl.DeleteProgram(lit_distance.program);
    if (fbo) gl.DeleteFramebuffers(1, &fbo);
    if (color_rb) gl.DeleteRenderbuffers(1, &color_rb);
    if (depth_rb) gl.DeleteRenderbuffers(1, &depth_rb);
    fbo = color_rb = depth_rb = mesh_vao = room_vao = ambient_program = 0;
    lit_plain.program = lit_distance.program = 0;
    mesh_vbo = mesh_ibo = mesh_instances = room_vbo = room_ibo = room_instance = frame_ubo = 0;
  }

  void move_objects(std::span<const glm::mat4> world_from_object) {
    script.set_object_transforms(world_from_object);
    const std::vector<InstanceData> instances = object_instances();
    if (!instances.empty()) {
      gl.BindBuffer(GL_ARRAY_BUFFER, mesh_instances);
      gl.BufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(instances.size() * sizeof(InstanceData)),
                       instances.data());
      gl.BindBuffer(GL_ARRAY_BUFFER, 0);
    }
    for (std::size_t i = 0; i < occluders.size() && i < script.objects().size(); ++i) {
      const glm::vec3 c(script.objects()[i].world_from_object[3]);
      occluders[i] = glm::vec4(c, occluders[i].w);
    }
    if (occluder_ssbo != 0 && occluder_count > 0) {
      gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, occluder_ssbo);
      gl.BufferSubData(GL_SHADER_STORAGE_BUFFER, 0, static_cast<GLsizeiptr>(occluder_count * sizeof(glm::vec4)),
                       occluders.data());
      gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    }
  }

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
  void draw_scene() {
    if (instance_count > 0) {
      if (mesh_closed) {
        gl.Enable(GL_CULL_FACE);
      } else {
        gl.Disable(GL_CULL_FACE);  // open meshes are seen from both sides
      }
      gl.BindVertexArray(mesh_vao);
      gl.DrawElementsInstanced(GL_TRIANGLES, mesh_index_count, GL_UNSIGNED_INT, nullptr,
                               instance_count);
    }
    gl.Enable(GL_CULL_FACE);
    gl.BindVertexArray(room_vao);
    gl.DrawElementsInstanced(GL_TRIANGLES, room_index_count, GL_UNSIGNED_INT, nullptr, 1);
  }

  // The state every additive pass starts from.
  void set_lit_state(const ShadowMark& mark) {
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.Viewport(0, 0, width, height);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_EQUAL);
    gl.DepthMask(GL_FALSE);
    gl.Disable(GL_POLYGON_OFFSET_FILL);
    gl.Enable(GL_BLEND);
    gl.BlendEquation(GL_FUNC_ADD);
    gl.BlendFunc(GL_ONE, GL_ONE);
    gl.CullFace(GL_BACK);
    gl.FrontFace(GL_CCW);
    gl.StencilMask(0);
    if (mark.kind == ShadowMarkKind::kStencil) {
      gl.Enable(GL_STENCIL_TEST);
      gl.StencilFunc(GL_EQUAL, 0, 0xff);
      gl.StencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    } else {
      gl.Disable(GL_STENCIL_TEST);
    }
    if (mark.kind == ShadowMarkKind::kDistanceMap) {
      lit = &lit_distance;
      gl.UseProgram(lit->program);
      lit->distance.set(gl, *mark.views);
      gl.Uniform1f(lit->shadow_bias, mark.bias);
    } else {
      lit = &lit_plain;
      gl.UseProgram(lit->program);
    }
    // The groupings' inputs (a shadow technique may have rebound units and buffers).
    if (shading) shading->bind();
    if (occluder_ssbo) gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, occluder_ssbo);
  }

  void full_screen_state() {
    gl.Disable(GL_DEPTH_TEST);
    gl.DepthMask(GL_FALSE);
    gl.Disable(GL_STENCIL_TEST);
    gl.Disable(GL_CULL_FACE);
    gl.BindVertexArray(empty_vao);
  }

  void render(std::int64_t frame, FrameStats& stats) {
    const std::size_t n = lights.size();
    if (stats.light_lit_ms.size() != n) {
      stats.light_lit_ms.assign(n, 0.0);
      stats.light_shadow_ms.assign(n, 0.0);
      stats.light_fragments.assign(n, 0);
    }
    stats.frame = frame;
    stats.counters = FrameCounters{};
    stats.ambient_ms = stats.shadow_ms = stats.lighting_ms = stats.prepare_ms = 0;
    stats.reflection_ms = stats.post_ms = stats.extras_ms = 0;
    stats.groupings = resources;
    if (plan.illumination == 0) {
      std::fill(stats.light_lit_ms.begin(), stats.light_lit_ms.end(), 0.0);
      std::fill(stats.light_shadow_ms.begin(), stats.light_shadow_ms.end(), 0.0);
      std::fill(stats.light_fragments.begin(), stats.light_fragments.end(), 0);
    }

    gl.Finish();
    const Clock::time_point frame_start = Clock::now();

    // Per-frame data: camera and lights (no allocation: `lights` is sized once).
    const CameraState camera =
        overrides != nullptr && overrides->has_camera ? overrides->camera : script.camera(frame);
    script.lights(frame, lights);
    if (overrides != nullptr) {
      for (std::size_t i = 0; i < overrides->light_pinned.size() && i < lights.size(); ++i) {
        if (overrides->light_pinned[i] != 0) lights[i].position = overrides->light_positions[i];
      }
    }
    if (plan.shading >= 0 && options.shading.light_intensity != 1.0f) {
      for (PointLight& l : lights) l.color *= options.shading.light_intensity;
    }
    upload_lights();
    FrameBlock block{};
    const glm::mat4 view_proj = camera.projection * camera.view;
    std::memcpy(block.view_proj, glm::value_ptr(view_proj), sizeof block.view_proj);
    block.eye[0] = camera.position.x;
    block.eye[1] = camera.position.y;
    block.eye[2] = camera.position.z;
    block.eye[3] = 1.0f;
    gl.BindBuffer(GL_UNIFORM_BUFFER, frame_ubo);
    gl.BufferSubData(GL_UNIFORM_BUFFER, 0, sizeof block, &block);
    gl.BindBufferBase(GL_UNIFORM_BUFFER, 0, frame_ubo);

    // Clear and the depth/ambient pass.
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.Viewport(0, 0, width, height);
    gl.Disable(GL_BLEND);
    gl.Disable(GL_STENCIL_TEST);
    gl.Disable(GL_SCISSOR_TEST);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl.DepthMask(GL_TRUE);
    gl.StencilMask(0xff);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    gl.CullFace(GL_BACK);
    gl.FrontFace(GL_CCW);
    gl.ClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    gl.ClearDepth(1.0);
    gl.ClearStencil(0);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
    gl.UseProgram(ambient_program);
    if (shading) shading->bind();
    gl.BeginQuery(GL_SAMPLES_PASSED, queries[0]);
    draw_scene();
    gl.EndQuery(GL_SAMPLES_PASSED);
    stats.counters.draw_calls += pass_draws;
    stats.counters.triangles += pass_triangles;
    stats.groupings.passes += plan.any() ? 1 : 0;
    if (plan.scene_ssao()) {
      // Shading high: ambient occlusion darkens the base pass before the lights add.
      ssao->run(camera.projection, kSsaoRadius, kSsaoStrength);
      gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
      gl.Viewport(0, 0, width, height);
      full_screen_state();
      gl.Enable(GL_BLEND);
      gl.BlendEquation(GL_FUNC_ADD);
      gl.BlendFunc(GL_DST_COLOR, GL_ZERO);
      gl.UseProgram(multiply_program);
      gl.ActiveTexture(GL_TEXTURE0);
      gl.BindTexture(GL_TEXTURE_2D, ssao->texture());
      gl.DrawArrays(GL_TRIANGLES, 0, 3);
      gl.Disable(GL_BLEND);
      gl.Enable(GL_DEPTH_TEST);
      gl.Enable(GL_CULL_FACE);
      stats.groupings.passes += 2;
    }
    check("ambient");
    Clock::time_point mark = frame_start;
    // With pass timing, the GL work since the last mark finished and timed: its
    // milliseconds, and the mark moved on; 0 without.
    const auto lap = [&]() {
      if (!options.time_passes) return 0.0;
      gl.Finish();
      const Clock::time_point now = Clock::now();
      const double ms = ms_between(mark, now);
      mark = now;
      return ms;
    };
    stats.ambient_ms = lap();

    const ShadowFrame shadow_frame{frame, &camera, std::span<const PointLight>(lights)};
    if (technique != nullptr) {
      technique->prepare_frame(shadow_frame);
      check("shadow prepare");
      stats.prepare_ms = lap();
    }

    // The additive passes, one per light, each after its shadow step.
    const ShadowMark no_shadow{};
    if (technique == nullptr) set_lit_state(no_shadow);
    // Illumination low: only the most important lights at the focus (the camera's target).
    std::size_t shaded = n;
    if (plan.illumination == 0) {
      shaded = static_cast<std::size_t>(select_important_lights(
          lights, camera.target, options.illumination.low_max_lights, selected));
    }
    stats.groupings.lights_shaded = plan.any() ? static_cast<int>(shaded) : 0;
    for (std::size_t k = 0; k < shaded; ++k) {
      const std::size_t i = plan.illumination == 0 ? static_cast<std::size_t>(selected[k]) : k;
      if (technique != nullptr) {
        // The entry state of the contract (shadow_technique.h).
        gl.DepthFunc(GL_LESS);
        gl.DepthMask(GL_FALSE);
        gl.Disable(GL_BLEND);
        gl.Disable(GL_STENCIL_TEST);
        gl.Enable(GL_CULL_FACE);
        gl.CullFace(GL_BACK);
        const ShadowMark shadow_mark = technique->mark_shadow(static_cast<int>(i), shadow_frame);
        check("shadow");
        stats.light_shadow_ms[i] = lap();
        stats.shadow_ms += stats.light_shadow_ms[i];
        set_lit_state(shadow_mark);
      }
      const PointLight& light = lights[i];
      gl.Uniform3fv(lit->light_position, 1, glm::value_ptr(light.position));
      gl.Uniform3fv(lit->light_color, 1, glm::value_ptr(light.color));
      gl.Uniform1f(lit->light_range, light.range);
      if (lit->light_baked >= 0) gl.Uniform1i(lit->light_baked, light.dynamic ? 0 : 1);
      gl.BeginQuery(GL_SAMPLES_PASSED, queries[1 + i]);
      draw_scene();
      gl.EndQuery(GL_SAMPLES_PASSED);
      stats.counters.draw_calls += pass_draws;
      stats.counters.triangles += pass_triangles;
      check("light");
      stats.light_lit_ms[i] = lap();
      stats.lighting_ms += stats.light_lit_ms[i];
    }
    stats.groupings.passes += plan.any() ? static_cast<int>(shaded) : 0;

    if (reflection) {
      // The cube map for this frame, then the reflective sphere into the scene target.
      reflection->update(lights);
      const int faces = reflection->faces_rendered_gpu();
      stats.groupings.cube_faces_rendered_gpu = faces;
      stats.groupings.cube_faces_uploaded = reflection->faces_uploaded();
      stats.counters.draw_calls += faces * pass_draws + 1;
      stats.counters.triangles += faces * pass_triangles;
      gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
      gl.Viewport(0, 0, width, height);
      gl.Disable(GL_STENCIL_TEST);
      reflection->draw_sphere(frame_ubo);
      stats.groupings.passes += faces + 1;
      check("reflection");
      stats.reflection_ms = lap();
    }
    if (extra_draw) {
      gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
      gl.Viewport(0, 0, width, height);
      gl.Disable(GL_STENCIL_TEST);
      extra_draw(Renderer::ExtraDrawContext{fbo, view_proj, camera.position, width, height, &stats.counters});
      check("extra draw");
      stats.extras_ms = lap();
    }
    if (post) {
      PostFrame pf;
      pf.view_proj = view_proj;
      const CameraState previous = script.camera(frame > 0 ? frame - 1 : 0);
      pf.prev_view_proj = previous.projection * previous.view;
      pf.projection = camera.projection;
      pf.near_plane = camera.near_plane;
      pf.far_plane = camera.far_plane;
      pf.focus_distance = glm::length(camera.target - camera.position);
      pf.light_count = lights_ssbo != 0 ? static_cast<int>(n) : 0;
      if (lights_ssbo) gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, lights_ssbo);
      gl.Disable(GL_BLEND);
      stats.groupings.passes += post->run(pf);
      check("post");
      stats.post_ms = lap();
    }
    gl.Finish();
    stats.frame_ms = ms_between(frame_start, Clock::now());

    // Counters (the results are ready: the frame has finished).
    GLuint64 samples = 0;
    gl.GetQueryObjectui64v(queries[0], GL_QUERY_RESULT, &samples);
    stats.counters.fragments_ambient = static_cast<std::int64_t>(samples);
    for (std::size_t k = 0; k < shaded; ++k) {
      const std::size_t i = plan.illumination == 0 ? static_cast<std::size_t>(selected[k]) : k;
      gl.GetQueryObjectui64v(queries[1 + i], GL_QUERY_RESULT, &samples);
      stats.light_fragments[i] = static_cast<std::int64_t>(samples);
      stats.counters.fragments_lighting += stats.light_fragments[i];
    }
    stats.counters.fragments = stats.counters.fragments_ambient + stats.counters.fragments_lighting;
    if (technique != nullptr) {
      const ShadowCounters sc = technique->counters();
      stats.counters.draw_calls += sc.draw_calls;
      stats.counters.shadow_draw_calls = sc.draw_calls;
      stats.counters.triangles += sc.triangles;
      stats.counters.silhouette_edges = sc.silhouette_edges;
      stats.counters.shadow_volume_triangles = sc.shadow_volume_triangles;
    }
    gl.BindVertexArray(0);
    gl.UseProgram(0);
  }

  // RGBA floats of `target`, upright.
  std::vector<float> read_floats(GLuint target) {
    std::vector<float> raw(static_cast<std::size_t>(width) * height * 4);
    gl.BindFramebuffer(GL_FRAMEBUFFER, target);
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
    gl.ReadPixels(0, 0, width, height, GL_RGBA, GL_FLOAT, raw.data());
    std::vector<float> out(raw.size());
    const std::size_t row = static_cast<std::size_t>(width) * 4;
    for (int y = 0; y < height; ++y) {
      std::memcpy(out.data() + static_cast<std::size_t>(y) * row,
                  raw.data() + static_cast<std::size_t>(height - 1 - y) * row, row * sizeof(float));
    }
    return out;
  }

  Image read() {
    const GLuint target = post ? post->output_fbo() : fbo;
    if (post && post->float_output()) {
      const std::vector<float> f = read_floats(target);
      Image image;
      image.width = width;
      image.height = height;
      image.rgba.resize(f.size());
      for (std::size_t i = 0; i < f.size(); ++i) {
        const float v = std::isfinite(f[i]) ? std::clamp(f[i], 0.0f, 1.0f) : 0.0f;
        image.rgba[i] = static_cast<std::uint8_t>(std::lround(v * 255.0f));
      }
      return image;
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, target);
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, readback.data());
    Image image;
    image.width = width;
    image.height = height;
    image.rgba.resize(readback.size());
    const std::size_t row = static_cast<std::size_t>(width) * 4;
    for (int y = 0; y < height; ++y) {  // GL's first row is the bottom one
      std::memcpy(image.rgba.data() + static_cast<std::size_t>(y) * row,
                  readback.data() + static_cast<std::size_t>(height - 1 - y) * row, row);
    }
    return image;
  }
};

Renderer::Renderer(Platform& platform, const scene::SceneSpec& spec, const Mesh& mesh,
                   const RendererOptions& options)
    : impl_(std::make_unique<Impl>(platform, spec, mesh, options)) {}

Renderer::~Renderer() = default;

void Renderer::set_frame_overrides(const FrameOverrides* overrides) {
  if (overrides != nullptr) {
    const std::size_t n = impl_->lights.size();
    const std::size_t pinned = overrides->light_pinned.size();
    if ((pinned != 0 && pinned != n) || overrides->light_positions.size() != pinned) {
      throw std::invalid_argument("Renderer::set_frame_overrides: light_pinned and light_positions must be "
                                  "empty or hold one entry per light (" + std::to_string(n) + ")");
    }
  }
  impl_->overrides = overrides;
}

void Renderer::set_shadow_technique(ShadowTechnique* technique) {
  impl_->technique = technique;
  if (technique != nullptr) technique->setup(impl_->shadow_setup());
}

void Renderer::set_object_transforms(std::span<const glm::mat4> world_from_object) {
  impl_->platform.make_current();
  impl_->move_objects(world_from_object);
}

void Renderer::set_extra_draw(std::function<void(const ExtraDrawContext&)> draw) {
  impl_->extra_draw = std::move(draw);
}

void Renderer::render_frame(std::int64_t frame, FrameStats& stats) { impl_->render(frame, stats); }

FrameStats Renderer::render_frame(std::int64_t frame) {
  FrameStats stats;
  impl_->render(frame, stats);
  return stats;
}

Image Renderer::read_image() { return impl_->read(); }

std::vector<float> Renderer::read_float_output() {
  if (!impl_->post || !impl_->post->float_output()) {
    throw std::logic_error(
        "Renderer::read_float_output needs shading very_high with ShadingSettings::float_output");
  }
  return impl_->read_floats(impl_->post->output_fbo());
}

std::vector<float> Renderer::read_scene_float() { return impl_->read_floats(impl_->fbo); }
const SceneScript& Renderer::script() const { return impl_->script; }
const Mesh& Renderer::mesh() const { return impl_->mesh; }
const EdgeAdjacency& Renderer::adjacency() const { return impl_->adjacency; }
int Renderer::width() const { return impl_->width; }
int Renderer::height() const { return impl_->height; }

}  // namespace frameplan::render
