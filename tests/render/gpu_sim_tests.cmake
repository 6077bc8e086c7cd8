# frameplan_gpu_sim_tests: GPU particles, the particle renderer and GPU physics against the
# CPU paths of frameplan_sim, on OSMesa llvmpipe. Included from
# tests/render/CMakeLists.txt.
add_executable(frameplan_gpu_sim_tests
  gpu_particles_test.cpp
  particle_renderer_test.cpp
  gpu_world_test.cpp
  gpu_box_test.cpp
  gpu_accuracy_test.cpp
  scene_simulation_test.cpp)
target_link_libraries(frameplan_gpu_sim_tests PRIVATE
  frameplan_gpu_sim GTest::gtest_main frameplan_options)
# White-box: the renderer test makes its framebuffer with the GL table.
target_include_directories(frameplan_gpu_sim_tests PRIVATE "${CMAKE_SOURCE_DIR}/render/src")
gtest_discover_tests(frameplan_gpu_sim_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT
  "OMP_WAIT_POLICY=passive;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
