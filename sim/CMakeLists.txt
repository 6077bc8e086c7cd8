# frameplan_sim: rigid-body physics and particles, CPU paths (thesis 4.3.5-4.3.6,
# claims PH, PA, C10, C11): the sim room of docs/design.md, free of GL; the GPU paths
# (frameplan_gpu_sim, under render/) build on it.
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_library(frameplan_sim
  src/physics/settings.cpp
  src/physics/collision.cpp
  src/physics/broad_phase.cpp
  src/physics/world.cpp
  src/physics/world_contacts.cpp
  src/physics/world_solver.cpp
  src/physics/scenes.cpp
  src/particles/settings.cpp
  src/particles/particle_system.cpp
  src/particles/update_kernels.cpp
  src/particles/effects.cpp
  src/accuracy.cpp)
target_include_directories(frameplan_sim PUBLIC include)
target_link_libraries(frameplan_sim
  PUBLIC OpenMP::OpenMP_CXX
  PRIVATE nlohmann_json::nlohmann_json frameplan_options)

# The Bullet peer (benchmarks and one accuracy test only; never linked into frameplan_sim).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(BULLET QUIET IMPORTED_TARGET bullet)
endif()
if(NOT BULLET_FOUND)
  frameplan_missing("Bullet (the physics peer)" "libbullet-dev")
endif()
if(BULLET_FOUND)
  add_library(frameplan_sim_bullet_peer peer/bullet_sphere_room.cpp)
  target_include_directories(frameplan_sim_bullet_peer PUBLIC peer)
  target_link_libraries(frameplan_sim_bullet_peer PUBLIC frameplan_sim PkgConfig::BULLET PRIVATE frameplan_options)
endif()
