# frameplan_scene: SceneSpec, the variant catalog, JSON read/write, features.
# No GL, no Ceres (DESIGN.md, module table).
add_library(frameplan_scene
  src/catalog.cpp
  src/features.cpp
  src/mesh_properties.cpp
  src/scene_json.cpp)
target_include_directories(frameplan_scene PUBLIC include)
target_link_libraries(frameplan_scene
  PRIVATE nlohmann_json::nlohmann_json frameplan_options)
