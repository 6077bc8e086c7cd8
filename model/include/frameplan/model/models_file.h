// A models file: one fitted cost model per variant, with where its data came from and how
// well it predicts configurations it did not see (MODELS.json, `frameplan fit`).
//
// fit_models() turns the performance database's summaries into models: rows of each
// variant become observations of its increment over the base frame measured on the same
// machine with the same features (frame.base), the candidate forms of model_forms.h are
// compared by cross-validation holding out whole light counts and, separately, whole
// meshes, and the winner is fitted on every row.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "frameplan/measure/perf_db.h"
#include "frameplan/model/cross_validation.h"
#include "frameplan/model/fit.h"

namespace frameplan::model {

struct VariantModel {
  std::string variant;
  std::string form;  // the chosen candidate's name
  std::string rationale;
  FitResult fit;
  CvResult cv_lights;  // held out by light count
  CvResult cv_meshes;  // held out by mesh
  int candidates = 0;
};

struct ModelsFile {
  std::string machine_key;
  std::string machine;  // human description (CPU, cores, renderer)
  std::string source;   // database path or dataset name
  int source_rows = 0;
  std::string created_at;
  std::string git_revision;
  std::map<std::string, VariantModel> variants;  // by "subsystem.variant" and "frame.base"
};

// Uses summaries with metric "frame_ms". Throws std::invalid_argument when the rows hold
// no frame.base measurement or come from more than one machine without `machine_key`
// choosing one.
ModelsFile fit_models(const std::vector<measure::FlatSummary>& rows, const std::string& source,
                      const std::string& machine_key = "", const FitOptions& options = {});

// JSON, written to a temporary file and renamed (nothing half-written).
void write_models_file(const ModelsFile& models, const std::string& path);
// Throws std::invalid_argument naming the file and JSON path.
ModelsFile read_models_file(const std::string& path);

// The observation a configuration's features make (frame_ms and sigma left 0).
Observation observation_of(const measure::ConfigurationRow& c);

}  // namespace frameplan::model
