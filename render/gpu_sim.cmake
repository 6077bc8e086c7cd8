# frameplan_gpu_sim: GLSL 4.30 compute-shader paths for particles and physics, and the
# particle renderer (thesis 4.3.5-4.3.6, claims C10, C11). Included from
# render/CMakeLists.txt. It links frameplan_render (the platform, the GL table) and
# frameplan_sim (levels, emitters, scenes, the CPU paths it is checked against), so
# frameplan_render itself stays independent of the simulation. Public headers carry no GL.
add_library(frameplan_gpu_sim
  src/compute_program.cpp
  src/gpu_accuracy.cpp
  src/gpu_stream_triad.cpp
  src/particles/gpu_particles.cpp
  src/particles/particle_renderer.cpp
  src/physics/gpu_world.cpp
  src/scene_simulation.cpp)
# The GPU physics kernels' GLSL, one file per kernel, embedded as string constants.
set(_physics_glsl common forces scan scatter sort_buckets contacts prepare solve integrate off_move off_rules
    off_commit)
list(TRANSFORM _physics_glsl PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/src/physics/glsl/")
list(TRANSFORM _physics_glsl APPEND ".comp")
set(_physics_glsl_header "${CMAKE_CURRENT_BINARY_DIR}/generated/physics_glsl.h")
add_custom_command(OUTPUT "${_physics_glsl_header}"
  COMMAND "${CMAKE_COMMAND}" -DOUT=${_physics_glsl_header} -DNAMESPACE=frameplan::render::physics::glsl
          "-DFILES=${_physics_glsl}" -P "${CMAKE_SOURCE_DIR}/cmake/EmbedGlsl.cmake"
  DEPENDS ${_physics_glsl} "${CMAKE_SOURCE_DIR}/cmake/EmbedGlsl.cmake"
  COMMENT "Embedding the GPU physics kernels' GLSL"
  VERBATIM)
target_sources(frameplan_gpu_sim PRIVATE "${_physics_glsl_header}")
target_include_directories(frameplan_gpu_sim
  PUBLIC include
  PRIVATE src "${CMAKE_CURRENT_BINARY_DIR}/generated")
target_link_libraries(frameplan_gpu_sim
  PUBLIC frameplan_render frameplan_sim glm::glm
  PRIVATE frameplan_options)
