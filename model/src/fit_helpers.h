// The fitting pipeline's helpers (fit_models.cpp): the rows as observations, the noise
// floor of repeated rows, the held-out results pooled, judged against the targets and
// described. Private to model/src.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "frameplan/model/cross_validation.h"
#include "frameplan/model/models_file.h"

namespace frameplan::model::fitting {

std::string subsystem_of(const std::string& variant);

std::string describe(const measure::FlatSummary& r);

// Kept row -> (slowest - fastest) / fastest of its configuration's runs.
using RepeatSpread = std::map<const measure::FlatSummary*, double>;

NoiseFloor noise_floor(const std::vector<const measure::FlatSummary*>& list, bool twins,
                       const RepeatSpread& repeats);

// How far a form's held-out errors are from the targets (median 5%, p95 15%): the worse
// of the two ratios, averaged over the hold-outs that could be made.
double distance_to_target(const CvResult& a, const CvResult& b);

// One line of VariantModel::forms_tried: a candidate's held-out errors and its distance to
// the targets, the one chosen marked.
std::string form_tried(const std::string& name, const std::vector<std::string>& replaces,
                       const CvResult& lights, const CvResult& meshes, double distance,
                       const std::string& count_name);

// Pools held-out results; `lists` gives each result's rows (for the noisy flags).
HeldOut pool(const std::vector<const CvResult*>& results,
             const std::vector<const std::vector<const measure::FlatSummary*>*>& lists);

std::vector<std::string> labels_of(const std::vector<Observation>& rows);

// The rows whose group under `labels` (one per row) is not `g`.
std::vector<Observation> without(const std::vector<Observation>& rows,
                                 const std::vector<std::string>& labels, const std::string& g);

void append(std::vector<double>& to, const std::vector<double>& v);

// Observations of a variant's rows, grouped by light count and by mesh (triangles per
// object), and the measured spread as each row's sigma.
std::vector<Observation> observations(const std::vector<const measure::FlatSummary*>& list,
                                      bool by_mesh);

std::vector<std::string> worst_rows(const std::vector<const measure::FlatSummary*>& list,
                                    const CvResult& cv, const char* how);

// Each held-out group's median and p95 (its rows' errors in `cv`), in the order of the
// groups' counts (lights, faces, objects, particles); a mesh group named by its built-in
// mesh when one has its faces. Each variant's errors are also pooled per subsystem.
using GroupErrors = std::map<std::string, std::vector<double>>;

std::string format_groups(const GroupErrors& errors, const std::string& how);

void held_out_rows(std::vector<HeldOutRow>& out_rows,
                   const std::vector<const measure::FlatSummary*>& list,
                   const std::vector<Observation>& obs, const CvResult& cv, const std::string& how);

}  // namespace frameplan::model::fitting
