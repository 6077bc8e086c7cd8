# The one executable; each subcommand is a thin file that parses flags and calls a module.
set(version_header "${CMAKE_CURRENT_BINARY_DIR}/generated/frameplan_version.h")
add_custom_target(frameplan_version
  COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUT=${version_header} -P "${CMAKE_SOURCE_DIR}/cmake/WriteVersion.cmake"
  BYPRODUCTS "${version_header}"
  COMMENT "Recording the git revision for frameplan --version")

add_executable(frameplan
  main.cpp
  scene_command.cpp
  db_command.cpp
  fuzzy_command.cpp
  select_command.cpp
  model_commands.cpp
  run_command.cpp
  bench_command.cpp
  timeline_command.cpp
  validate_command.cpp
  tune_command.cpp
  calibrate_command.cpp
  accuracy_command.cpp
  accuracy_sim.cpp
  report_command.cpp
  llvmpipe_env.cpp
  default_models.cpp)
add_dependencies(frameplan frameplan_version)
target_include_directories(frameplan PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}"
                                             "${CMAKE_CURRENT_BINARY_DIR}/generated")
target_link_libraries(frameplan PRIVATE
  frameplan_scene frameplan_measure frameplan_harness frameplan_validate frameplan_sim frameplan_render frameplan_model
  frameplan_fuzzy CLI11::CLI11 nlohmann_json::nlohmann_json frameplan_options)
# GPU rows of `accuracy --subsystem physics|particles` (render/gpu_sim.cmake).
target_link_libraries(frameplan PRIVATE frameplan_gpu_sim)

target_compile_definitions(frameplan PRIVATE FRAMEPLAN_DATA_DIR="${CMAKE_SOURCE_DIR}/data")

