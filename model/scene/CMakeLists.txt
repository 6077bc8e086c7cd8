# frameplan_scene: SceneSpec, the variant catalog, JSON read/write, features, the scene
# layout. No GL, no Ceres (docs/design.md, module table); GLM for the layout's vectors.
add_library(frameplan_scene
  src/catalog.cpp
  src/layout.cpp
  src/features.cpp
  src/mesh_properties.cpp
  src/scene_json.cpp)
target_include_directories(frameplan_scene PUBLIC include)
target_link_libraries(frameplan_scene
  PUBLIC glm::glm
  PRIVATE nlohmann_json::nlohmann_json frameplan_options)
