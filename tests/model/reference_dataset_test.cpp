// The committed reference dataset (data/perf/84017e46351272e3/reference.csv) and the
// models file fitted from it (data/models/84017e46351272e3.json): the file is the fit of
// the data, frames on this machine are the sum of their parts, and the held-out errors
// and noise floor the file reports are the ones the data give.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "frameplan/measure/perf_db.h"
#include "frameplan/model/composition.h"
#include "frameplan/model/models_file.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::model {
namespace {

const std::string kData = std::string(FRAMEPLAN_SOURCE_DIR) + "/data";
const std::string kCsv = kData + "/perf/84017e46351272e3/reference.csv";
const std::string kModels = kData + "/models/84017e46351272e3.json";

const std::vector<measure::FlatSummary>& reference_rows() {
  static const std::vector<measure::FlatSummary> rows = [] {
    const std::string db_path = (std::filesystem::temp_directory_path() /
                                 ("frameplan_reference_" + std::to_string(::getpid()) + ".sqlite"))
                                    .string();
    std::vector<measure::FlatSummary> out;
    {
      measure::PerfDb db = measure::PerfDb::open(db_path, measure::PerfDb::Mode::kCreate);
      db.import_csv(kCsv);
      out = db.summaries();
    }
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db_path + suffix);
    return out;
  }();
  return rows;
}

double median_of(std::vector<double> v) { return quantile(std::move(v), 0.5); }

// The fit of the committed rows, once (a full fit is slow): it keeps every held-out error, which
// the file keeps only summarised.
const ModelsFile& refitted() {
  static const ModelsFile m = fit_models(reference_rows(), "reference.csv");
  return m;
}

TEST(ReferenceDataset, CommittedModelsFileIsTheFitOfTheCommittedDataset) {
  const ModelsFile& fitted = refitted();
  const ModelsFile committed = read_models_file(kModels);
  EXPECT_EQ(committed.machine_key, fitted.machine_key);
  ASSERT_EQ(committed.variants.size(), fitted.variants.size());
  for (const auto& [name, m] : fitted.variants) {
    ASSERT_EQ(committed.variants.count(name), 1u) << name;
    const VariantModel& c = committed.variants.at(name);
    EXPECT_EQ(c.form, m.form) << name;
    ASSERT_EQ(c.fit.terms.size(), m.fit.terms.size()) << name;
    for (std::size_t k = 0; k < m.fit.terms.size(); ++k) {
      EXPECT_EQ(c.fit.terms[k].name, m.fit.terms[k].name) << name;
      // Relative 1e-6: the JSON keeps 17 digits; the solver's last bits may differ.
      EXPECT_NEAR(c.fit.theta[k], m.fit.theta[k], 1e-6 * m.fit.theta[k] + 1e-15) << name;
    }
    EXPECT_NEAR(c.cv_lights.median_abs_rel_error, m.cv_lights.median_abs_rel_error, 1e-6);
    EXPECT_NEAR(c.cv_meshes.p95_abs_rel_error, m.cv_meshes.p95_abs_rel_error, 1e-6);
  }
  EXPECT_EQ(committed.subsystems.count("frame"), 1u);
  EXPECT_EQ(committed.subsystems.count("shadows"), 1u);
}

// Every shadow and grouping row is a whole frame (base + the variant). On llvmpipe the
// "GPU" runs on the two CPU cores, so nothing overlaps: the frame is the sum of the base
// and the variant's increment. The alternative, the two overlapping (frame = the larger
// part), is far off. (Physics and particle rows are one simulation step, not frames.)
TEST(ReferenceDataset, FramesAreTheSumOfTheirParts) {
  const ModelsFile models = read_models_file(kModels);
  EXPECT_EQ(models.composition, "sum");
  std::vector<double> sum_errors, max_errors;
  for (const measure::FlatSummary& r : reference_rows()) {
    if (r.summary.metric != "frame_ms" || r.configuration.variant == "frame.base") continue;
    const std::string& variant = r.configuration.variant;
    if (variant.rfind("physics.", 0) == 0 || variant.rfind("particles.", 0) == 0) continue;
    const auto features = nlohmann::json::parse(r.configuration.features_json);
    const scene::SceneSpec spec = scene::parse_scene(features.at("spec").dump(), "row");
    ASSERT_EQ(spec.effects.size(), 1u) << r.configuration.config_key;
    const FramePrediction sum = predict_frame(models, spec, {}, Composition::kSum);
    const FramePrediction pipelined = predict_frame(models, spec, {}, Composition::kPipelined);
    ASSERT_EQ(sum.parts.size(), 2u);
    ASSERT_TRUE(sum.unmodelled.empty());
    // Every part here but reflection.medium's CPU cube map is GPU-side: the pipelined
    // maximum of the CPU and GPU sums is then the sum.
    if (variant != "reflection.medium") {
      EXPECT_NEAR(pipelined.frame_ms, sum.frame_ms, 1e-9 * sum.frame_ms) << variant;
    } else {
      EXPECT_LT(pipelined.frame_ms, sum.frame_ms) << variant;
    }
    const double measured = r.summary.stats.median;
    const double overlap = std::max(sum.parts[0].cost.frame_ms, sum.parts[1].cost.frame_ms);
    sum_errors.push_back(std::fabs(sum.frame_ms - measured) / measured);
    max_errors.push_back(std::fabs(overlap - measured) / measured);
  }
  // The reference and objects sweeps' shadow rows, and the groupings sweep, each measured
  // in two passes (scripts/measure_reference.sh).
  ASSERT_EQ(sum_errors.size(), 2 * (280u + 216u + 150u));
  std::printf("composed in-sample over %zu full frames: sum median %.1f%%, overlap median %.1f%%\n",
              sum_errors.size(), 100 * median_of(sum_errors), 100 * median_of(max_errors));
  // In-sample (the held-out figures are in the file): the target for composed frames is
  // 8% median; overlapping parts would miss by a quarter or more.
  EXPECT_LE(median_of(sum_errors), 0.08);
  EXPECT_GE(median_of(max_errors), 0.25);
}

// A frame's interval combines its parts' half-widths. A tiny frame has parts whose
// intervals reach below 0 ms and are clipped there; the frame's interval must still be at
// least as wide above its centre as each part's (before the fix a 16x16 frame with post
// low came out narrower than its base; the case is now shadow maps at no lights, whose
// part reaches below 0 ms with the shipped models).
TEST(ReferenceDataset, FrameIntervalIsAsWideAsItsWidestPartWhenClippedAtZero) {
  const ModelsFile models = read_models_file(kModels);
  const scene::SceneSpec spec = scene::parse_scene(
      R"({"resolution": [16, 16], "mesh": "tiger", "objects": 1,
          "lights": {"static": 0, "dynamic": 0}, "effects": {"shadows": "shadow_map"}})",
      "tiny");
  const FramePrediction p = predict_frame(models, spec);
  ASSERT_EQ(p.parts.size(), 2u);
  bool clipped = false;
  for (const PartPrediction& part : p.parts) {
    ASSERT_TRUE(part.modelled) << part.variant;
    clipped = clipped || part.cost.low_ms == 0.0;
    EXPECT_GE(p.high_ms - p.frame_ms, part.cost.high_ms - part.cost.frame_ms - 1e-12) << part.variant;
  }
  EXPECT_TRUE(clipped) << "the case needs a part clipped at 0 ms";
}

TEST(ReferenceDataset, NoiseFloorAndHeldOutErrorsAreStored) {
  const ModelsFile m = read_models_file(kModels);
  const VariantModel& base = m.variants.at("frame.base");
  // 40 configurations measured with static and with dynamic lights: the same base work.
  EXPECT_EQ(base.noise.twin_pairs, 40);
  EXPECT_GT(base.noise.twin_median, 0);
  EXPECT_LT(base.noise.twin_median, base.noise.twin_p95);
  EXPECT_EQ(base.noise.rows, 80 + 36);  // the reference and objects sweeps
  // Each held-out group's own errors, by light count and by mesh, the meshes named.
  ASSERT_EQ(base.by_group.size(), 2u);
  EXPECT_EQ(base.by_group[0].rfind("by lights: 1 ", 0), 0u) << base.by_group[0];
  EXPECT_NE(base.by_group[1].find("; shapes (4136 faces) "), std::string::npos) << base.by_group[1];
  EXPECT_NE(base.by_group[1].find("(20 rows)"), std::string::npos) << base.by_group[1];
  ASSERT_EQ(m.subsystems.at("shadows").by_group.size(), 2u);
  EXPECT_NE(m.subsystems.at("shadows").by_group[1].find("battleship (9664 faces)"),
            std::string::npos);
  ASSERT_EQ(m.subsystems.at("particles").by_group.size(), 1u);
  EXPECT_EQ(m.subsystems.at("particles").by_group[0].rfind("by particles: 1500 ", 0), 0u);
  for (const auto& [name, v] : m.variants) {
    const bool simulated = name.rfind("physics.", 0) == 0 || name.rfind("particles.", 0) == 0;
    const bool grouping = !simulated && name != "frame.base" && name.rfind("shadows.", 0) != 0;
    if (simulated) {
      // One step per row, fitted alone, held out by whole object or particle counts.
      EXPECT_FALSE(v.on_base) << name;
      EXPECT_EQ(v.cv_lights.folds, name.rfind("physics.", 0) == 0 ? 9 : 10) << name;
    } else if (grouping) {
      // One mesh in the groupings sweep: only light counts can be held out.
      EXPECT_TRUE(v.on_base) << name;
      EXPECT_GE(v.cv_lights.folds, 5) << name;  // 5 to 8 light counts per subsystem
      EXPECT_EQ(v.cv_meshes.folds, 0) << name;
    } else {
      EXPECT_EQ(v.cv_lights.folds, 5) << name;  // 1, 2, 4, 8, 16 lights
      EXPECT_EQ(v.cv_meshes.folds, 4) << name;  // tiger, car, shapes, battleship
      EXPECT_EQ(v.on_base, name != "frame.base") << name;
      EXPECT_EQ(v.cv_meshes.predictions, v.noise.rows) << name;
    }
    EXPECT_EQ(v.cv_lights.predictions, v.noise.rows) << name;
    for (const CvResult* cv : {&v.cv_lights, &v.cv_meshes}) {
      EXPECT_GE(cv->coverage90, 0) << name;
      EXPECT_LE(cv->coverage90, 1) << name;
      EXPECT_LE(cv->median_abs_rel_error, cv->p95_abs_rel_error) << name;
    }
    EXPECT_FALSE(v.worst.empty()) << name;
  }
  const SubsystemAccuracy& shadows = m.subsystems.at("shadows");
  EXPECT_EQ(shadows.variants.size(), 6u);
  EXPECT_EQ(shadows.lights.predictions, 280 + 216);
  EXPECT_EQ(shadows.meshes.predictions, 280 + 216);
}

// The shipped intervals are calibrated on held-out groups (cross_validation.h): over all
// held-out rows of every subsystem the 90% interval covers 85-95% of them, where the
// covariance interval alone covers fewer; per subsystem, with as few as 30 rows in 5 to
// 10 correlated groups, at least 80%.
TEST(ReferenceDataset, HeldOutIntervalsAreCalibrated) {
  const ModelsFile m = read_models_file(kModels);
  int inside = 0, inside_raw = 0, total = 0;
  for (const auto& [name, a] : m.subsystems) {
    for (const HeldOut* h : {&a.lights, &a.meshes}) {
      if (h->predictions == 0) continue;
      EXPECT_GE(h->coverage90, 0.80) << name;
      inside += static_cast<int>(std::lround(h->coverage90 * h->predictions));
      inside_raw += static_cast<int>(std::lround(h->coverage90_raw * h->predictions));
      total += h->predictions;
    }
  }
  ASSERT_GT(total, 0);
  const double coverage = inside / static_cast<double>(total);
  std::printf("held-out 90%% intervals cover %.1f%% of %d rows (covariance alone %.1f%%)\n",
              100 * coverage, total, 100.0 * inside_raw / total);
  EXPECT_GE(coverage, 0.85);
  EXPECT_LE(coverage, 0.95);
  EXPECT_LT(inside_raw, inside);
  for (const auto& [name, v] : m.variants) EXPECT_GE(v.fit.interval_scale, 0) << name;
}

// Illumination low shades at most 8 lights (work_features.h): its held-out frames at 12
// to 65 lights are predicted from the base at the shaded count, not the base at every
// light plus a non-negative increment (which missed by several hundred percent). Its
// Lambert-only light passes cost less per lit pixel than the base's
// (data/perf/84017e46351272e3/README.md): its increment is over the base without the
// base's per-light shading (VariantModel::replaces_base); over the whole base it missed
// every held-out frame by far.
TEST(ReferenceDataset, IlluminationLowFollowsTheShadedLights) {
  const ModelsFile m = read_models_file(kModels);
  const VariantModel& low = m.variants.at("illumination.low");
  EXPECT_TRUE(low.on_base);
  EXPECT_EQ(low.replaces_base, std::vector<std::string>{"lights*pixels"});
  EXPECT_LT(low.cv_lights.median_abs_rel_error, 0.05);
  EXPECT_LT(low.cv_lights.p95_abs_rel_error, 0.15);
  scene::SceneSpec spec;
  spec.width = 320;
  spec.height = 180;
  spec.mesh = "car";
  spec.effects[scene::Subsystem::kIllumination] = {false, "low"};
  spec.dynamic_lights = 8;
  const double at8 = predict_frame(m, spec).frame_ms;
  spec.dynamic_lights = 65;
  const double at65 = predict_frame(m, spec).frame_ms;
  // Only the ranking of the extra lights may add to the frame: within 20% of 8 lights'.
  EXPECT_LE(at65, 1.2 * at8);
  EXPECT_GE(at65, at8);
}

// Where the reference dataset meets the models' accuracy targets (held out, median <= 5%,
// p95 <= 15%; composed full frames <= 8% median), pinned so a change to the models that
// loses them shows. The base frame's p95, the shadow algorithms' p95 held out by mesh and
// the particles' p95 do not meet them yet on these rows, which lack the camera sweeps
// measured since (objects_wide, objects_offscreen): data/perf/84017e46351272e3/README.md.
TEST(ReferenceDataset, HeldOutErrorsMeetTheTargetsWhereTheyAreMet) {
  const ModelsFile& m = refitted();
  EXPECT_LE(m.subsystems.at("frame").lights.median_abs_rel_error, 0.05);
  EXPECT_LE(m.subsystems.at("frame").meshes.median_abs_rel_error, 0.05);
  // Every object's faces cost in every pass, culled or in view or not, and the fragment
  // work objects add is the blocks along their triangles' edges (basis.h kEdgePixels):
  // held out by light count the base frame's p95 is lower than with the form that counted
  // the fill their silhouettes cover and the triangles past culling (by mesh about the
  // same). On rows that include cameras that see every object small or none
  // (data/sweeps/objects_wide.json, objects_offscreen.json) both are lower by far
  // (data/perf/6aec72d885c7b916/README.md).
  EXPECT_NE(m.variants.at("frame.base").form.find("edges"), std::string::npos);
  EXPECT_LE(m.subsystems.at("frame").meshes.p95_abs_rel_error, 0.185);
  EXPECT_LE(m.subsystems.at("frame").lights.p95_abs_rel_error, 0.165);
  for (const char* name : {"shading", "illumination", "reflection", "post"}) {
    const SubsystemAccuracy& a = m.subsystems.at(name);
    EXPECT_LE(a.lights.median_abs_rel_error, 0.05) << name;
    EXPECT_LE(a.lights.p95_abs_rel_error, 0.15) << name;
    if (a.meshes.predictions > 0) {
      EXPECT_LE(a.meshes.median_abs_rel_error, 0.05) << name;
      EXPECT_LE(a.meshes.p95_abs_rel_error, 0.15) << name;
    }
  }
  std::vector<double> composed;
  for (const auto& [name, v] : m.variants) {
    if (!v.on_base) continue;
    for (double e : v.cv_lights.abs_rel_errors) composed.push_back(e);
  }
  ASSERT_EQ(composed.size(), 646u);
  EXPECT_LE(median_of(composed), 0.08);

  // Shadow volumes of casters out of view are mostly clipped: with its in-view volume
  // triangles chan_durand held out by light count misses less than without them, and less
  // again with the casters' fill and edges and its volumes' fill too.
  EXPECT_NE(m.variants.at("shadows.chan_durand").form.find("in view"), std::string::npos);
  EXPECT_LE(m.variants.at("shadows.chan_durand").cv_lights.p95_abs_rel_error, 0.16);

  // Where each light sits sets what its shadow volumes cost: at 125 objects one light's
  // volumes can cost several times another's (scene/layout.h). depth_fail and octree_sse
  // take a form with the extrusions' screen span, and holding out a light count no longer
  // misses the many-object rows by far; without it neither meets the p95 target, nor does
  // the shadows subsystem. (In this test, not one of its own: each test refits in its own
  // process, and a refit is slow, slower still under ASan.) With the side quads' terms
  // below, both meet the bounds pinned here.
  for (const char* name : {"shadows.depth_fail", "shadows.octree_sse"}) {
    const VariantModel& v = m.variants.at(name);
    EXPECT_NE(v.form.find("spanned"), std::string::npos) << name << ": " << v.form;
    EXPECT_LE(v.cv_lights.median_abs_rel_error, 0.045) << name;
    EXPECT_LE(v.cv_lights.p95_abs_rel_error, 0.15) << name;
  }
  EXPECT_LE(m.subsystems.at("shadows").lights.median_abs_rel_error, 0.05);
  // A shadow volume's cost is its silhouette's, not its faces': with the side quads' own
  // terms (the mesh's expected silhouette edges and their length, basis.h kSilhouetteEdges,
  // kVolumeSideSpan), the cube maps' fragments counted along the casters' triangles' edges
  // (kCubeEdgeTexels) and thakur's ridge loops per silhouette edge, the shadows subsystem
  // misses less held out by light count and by mesh, on these rows and on the rows with
  // every mesh at many objects (data/perf/*/README.md).
  EXPECT_LE(m.subsystems.at("shadows").lights.p95_abs_rel_error, 0.135);
  EXPECT_LE(m.subsystems.at("shadows").meshes.median_abs_rel_error, 0.05);
  EXPECT_LE(m.subsystems.at("shadows").meshes.p95_abs_rel_error, 0.185);
  EXPECT_NE(m.variants.at("shadows.thakur").form.find("silhouettes"), std::string::npos);
  EXPECT_NE(m.variants.at("shadows.shadow_map").form.find("texel edges"), std::string::npos);
  for (const char* name : {"shadows.depth_fail", "shadows.octree_sse"}) {
    EXPECT_NE(m.variants.at(name).form.find("side quads"), std::string::npos) << name;
  }

  // The GPU physics step costs what its hashed grid scans (work_features.h
  // gpu_grid_buckets): with the table's buckets and their load in the form, holding out
  // an object count no longer misses 2000 bodies by far (data/perf/84017e46351272e3/README.md).
  for (const char* name : {"physics.gpu.off", "physics.gpu.low", "physics.gpu.high",
                           "physics.gpu.very_high"}) {
    const VariantModel& v = m.variants.at(name);
    EXPECT_NE(v.form.find("hashed grid"), std::string::npos) << name << ": " << v.form;
    EXPECT_LE(v.cv_lights.p95_abs_rel_error, 0.15) << name;
  }
  EXPECT_LE(m.subsystems.at("physics").lights.median_abs_rel_error, 0.05);
  EXPECT_LE(m.subsystems.at("physics").lights.p95_abs_rel_error, 0.15);
}

}  // namespace
}  // namespace frameplan::model
