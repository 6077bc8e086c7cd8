# GPU physics and particle microbenchmarks (thesis C10, C11), CPU paths in the same
# binary and the same run. Included from measure/CMakeLists.txt. Run with
# OMP_WAIT_POLICY=passive on a shared machine.
if(TARGET frameplan_gpu_sim)
  add_executable(gpu_sim_benchmark "${CMAKE_CURRENT_LIST_DIR}/benchmarks/gpu_sim_benchmark.cpp")
  target_link_libraries(gpu_sim_benchmark PRIVATE frameplan_gpu_sim benchmark::benchmark frameplan_options)
endif()
