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
target_include_directories(frameplan_gpu_sim
  PUBLIC include
  PRIVATE src)
target_link_libraries(frameplan_gpu_sim
  PUBLIC frameplan_render frameplan_sim glm::glm
  PRIVATE frameplan_options)
