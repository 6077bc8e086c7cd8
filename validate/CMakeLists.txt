# frameplan_validate: the thesis's scenarios, their replay through the selector against
# the models and the real renderer, and the report.
add_library(frameplan_validate
  src/scenario.cpp
  src/replay.cpp
  src/decide.cpp
  src/best_fit.cpp
  src/tune.cpp
  src/report.cpp
  src/report_html.cpp
  src/rule_analysis.cpp
  src/crossovers.cpp
  src/tables_data.cpp
  src/thresholds.cpp
  src/tables.cpp
  src/claims.cpp
  src/figures.cpp
  src/figures_accuracy.cpp
  src/report_screenshots.cpp
  src/report_plan.cpp
  src/live.cpp)
target_include_directories(frameplan_validate PUBLIC include)
target_link_libraries(frameplan_validate
  PUBLIC frameplan_scene frameplan_fuzzy frameplan_model frameplan_harness frameplan_gpu_sim
  PRIVATE nlohmann_json::nlohmann_json frameplan_options)
