# frameplan_model: cost-model forms, fitting (Ceres), cross-validation, prediction with
# intervals, capacity planning. Ceres stays inside src/ (docs/design.md, module table).
find_package(Ceres QUIET)
if(NOT Ceres_FOUND)
  frameplan_missing("Ceres Solver" "libceres-dev")
endif()
find_package(Eigen3 QUIET NO_MODULE)
if(NOT Eigen3_FOUND)
  frameplan_missing("Eigen" "libeigen3-dev")
endif()
add_library(frameplan_model
  src/basis.cpp
  src/cross_validation.cpp
  src/fit.cpp
  src/model_forms.cpp
  src/composition.cpp
  src/models_file.cpp
  src/fit_models.cpp
  src/fit_helpers.cpp
  src/student_t.cpp
  src/work_features.cpp
  src/calibrate.cpp)
target_include_directories(frameplan_model PUBLIC include)
target_link_libraries(frameplan_model
  PUBLIC frameplan_scene frameplan_measure
  PRIVATE Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json frameplan_options)
