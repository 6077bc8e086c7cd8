# frameplan_measure: the performance database (SQLite), robust statistics; the frame
# harness and sweeps join it. Included from the top-level CMakeLists.txt.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SQLITE3 QUIET IMPORTED_TARGET sqlite3)
if(NOT SQLITE3_FOUND)
  frameplan_missing("SQLite 3" "libsqlite3-dev")
endif()
add_library(frameplan_measure
  ${CMAKE_CURRENT_LIST_DIR}/src/stats.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/heap.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/perf_db.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/machine_info.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/perf_csv.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/benchmark_import.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/sweep.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/system_monitor.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/host_probe.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/timeline.cpp)
target_include_directories(frameplan_measure PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include)
target_link_libraries(frameplan_measure
  PUBLIC frameplan_scene
  PRIVATE PkgConfig::SQLITE3 nlohmann_json::nlohmann_json frameplan_options)

# frameplan_harness: the frame harness and `frameplan bench`, which need the renderer.
# Kept apart from frameplan_measure so the models (which read the database's rows) do not
# link OpenGL.
add_library(frameplan_harness
  ${CMAKE_CURRENT_LIST_DIR}/src/frame_harness.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/bench.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/timeline_runner.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/sim_harness.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/ruler.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/counters_json.cpp)
target_include_directories(frameplan_harness PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include)
target_link_libraries(frameplan_harness
  PUBLIC frameplan_measure frameplan_render
  PRIVATE frameplan_sim frameplan_gpu_sim nlohmann_json::nlohmann_json frameplan_options)
