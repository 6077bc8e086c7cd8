# frameplan_render: headless OpenGL 4.5 (OSMesa or EGL), meshes, the thesis scene and its
# forward passes (docs/design.md decisions 1, 3, 4). GL stays inside src/: public headers carry
# no GL types, so modules that use the renderer do not see GL.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)

add_library(frameplan_render
  src/edge_adjacency.cpp
  src/gl_functions.cpp
  src/gl_program.cpp
  src/image.cpp
  src/image_metrics.cpp
  src/mesh_builtin.cpp
  src/obj_loader.cpp
  src/platform.cpp
  src/platform_egl.cpp
  src/platform_osmesa.cpp
  src/reflection/cpu_cube_renderer.cpp
  src/renderer.cpp
  src/renderer_setup.cpp
  src/renderer_frame.cpp
  src/run.cpp
  src/scene_script.cpp
  # Shadow algorithms (CLAIMS.md SH): one file per catalog variant id.
  src/shadows/accuracy.cpp
  src/shadows/angular_table.cpp
  src/shadows/chan_durand.cpp
  src/shadows/distance_map.cpp
  src/shadows/depth_fail.cpp
  src/shadows/factory.cpp
  src/shadows/gl_util.cpp
  src/shadows/mccool.cpp
  src/shadows/octree.cpp
  src/shadows/octree_sse.cpp
  src/shadows/reference_raycast.cpp
  src/shadows/shadow_map.cpp
  src/shadows/shadow_volume.cpp
  src/shadows/silhouette.cpp
  src/shadows/thakur.cpp
  # Quality groupings (CLAIMS.md SQ, LI, RR, PP).
  src/lighting/illumination.cpp
  src/post/post_chain.cpp
  src/post/ssao.cpp
  src/reflection/reflection_stage.cpp
  src/shading/grouping_accuracy.cpp
  src/shading/grouping_plan.cpp
  src/shading/shading_stage.cpp)
target_include_directories(frameplan_render
  PUBLIC include
  PRIVATE src)
target_link_libraries(frameplan_render
  PUBLIC frameplan_scene glm::glm
  PRIVATE PkgConfig::OSMESA PkgConfig::EGL frameplan_options)

# GPU particles and physics: compute shaders beside the CPU paths of frameplan_sim.
include("${CMAKE_CURRENT_SOURCE_DIR}/gpu_sim.cmake")
