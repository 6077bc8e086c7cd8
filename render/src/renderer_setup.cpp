// Building the renderer: its target, programs, geometry and the quality groupings'
// resources, and releasing them (renderer_impl.h).
#include "renderer_impl.h"

namespace frameplan::render {

Renderer::Impl::Impl(Platform& p, const scene::SceneSpec& spec, const Mesh& source,
                     const RendererOptions& o)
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

void Renderer::Impl::create_target() {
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
    throw std::runtime_error(
        "renderer: the " + std::to_string(width) + "x" + std::to_string(height) +
        " RGBA8 + DEPTH24_STENCIL8 framebuffer is incomplete (status 0x" + hex(status) + ")");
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

void Renderer::Impl::create_programs() {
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
    fragment[2] = compile_shader(gl, GL_FRAGMENT_SHADER, shaders::kLitFragmentBody,
                                 "lit_distance.frag", shaders::kLitDistanceHeader);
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

void Renderer::Impl::create_grouped_programs() {
  auto build = [&](bool lit, bool cube, const char* name) {
    const std::string header = shading_header(plan, lit, cube);
    const std::string vertex = header + shaders::kGroupedVertex;
    const std::string fragment =
        header + shaders::kSurfaceCommon + (lit ? shaders::kLitFragment : shaders::kBaseFragment);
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
    gl.Uniform1f(gl.GetUniformLocation(program, "u_parallax_scale"),
                 options.shading.parallax_scale);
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

void Renderer::Impl::create_groupings() {
  if (!plan.any()) return;
  gl.GenVertexArrays(1, &empty_vao);
  const std::size_t n = lights.size();
  // Occluder spheres: the objects' bounding spheres (lighting/illumination.h).
  const float radius = script.object_radius() * options.illumination.occluder_scale;
  for (const ObjectInstance& o : script.objects()) {
    occluders.emplace_back(glm::vec3(o.world_from_object[3]), radius);
  }
  if (plan.illumination == 1) {
    occluder_count =
        std::min<int>(static_cast<int>(occluders.size()), options.illumination.max_occluders);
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

void Renderer::Impl::upload(const Mesh& m, const std::vector<InstanceData>& instances, GLuint& vao,
                            GLuint& vbo, GLuint& ibo, GLuint& instance_buffer,
                            GLsizei& index_count) {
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
  gl.BufferData(
      GL_ARRAY_BUFFER,
      static_cast<GLsizeiptr>(std::max<std::size_t>(instances.size(), 1) * sizeof(InstanceData)),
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

std::vector<InstanceData> Renderer::Impl::object_instances() const {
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

void Renderer::Impl::create_geometry() {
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

void Renderer::Impl::destroy() {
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
  const GLuint buffers[] = {mesh_vbo, mesh_ibo,      mesh_instances, room_vbo,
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

}  // namespace frameplan::render
