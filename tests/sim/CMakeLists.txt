add_executable(frameplan_sim_tests
  collision_test.cpp
  physics_settings_test.cpp
  world_test.cpp
  hard_cases_test.cpp
  particles_test.cpp
  effects_test.cpp
  accuracy_test.cpp)
target_link_libraries(frameplan_sim_tests PRIVATE
  frameplan_sim GTest::gtest_main frameplan_options)
if(TARGET frameplan_sim_bullet_peer)
  # Bullet is the peer of one accuracy test (peer_accuracy_test.cpp), see sim/peer/.
  target_sources(frameplan_sim_tests PRIVATE peer_accuracy_test.cpp)
  target_link_libraries(frameplan_sim_tests PRIVATE frameplan_sim_bullet_peer)
endif()
target_compile_definitions(frameplan_sim_tests PRIVATE
  FRAMEPLAN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")
# Passive waiting: on a loaded machine spinning OpenMP threads steal the cores they wait for.
gtest_discover_tests(frameplan_sim_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive")
