# Physics and particle microbenchmarks (thesis C10, C11). Included from
# measure/CMakeLists.txt with `include(sim_benchmarks.cmake)`; needs the frameplan_sim target.
# Run them with OMP_WAIT_POLICY=passive on a shared machine (see the report in the sources).
set(_sim_bench_dir "${CMAKE_CURRENT_LIST_DIR}/benchmarks")
if(TARGET frameplan_sim)
  add_executable(physics_benchmark "${_sim_bench_dir}/physics_benchmark.cpp")
  target_link_libraries(physics_benchmark PRIVATE frameplan_sim benchmark::benchmark frameplan_options)
  if(TARGET frameplan_sim_bullet_peer)
    target_link_libraries(physics_benchmark PRIVATE frameplan_sim_bullet_peer)
    target_compile_definitions(physics_benchmark PRIVATE FRAMEPLAN_HAVE_BULLET=1)
  endif()
  add_executable(particles_benchmark "${_sim_bench_dir}/particles_benchmark.cpp")
  target_link_libraries(particles_benchmark PRIVATE frameplan_sim benchmark::benchmark frameplan_options)
endif()
