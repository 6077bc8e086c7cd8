#include "frameplan/model/models_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "frameplan/model/composition.h"
#include "frameplan/model/work_features.h"
#include "synthetic_rows.h"

namespace frameplan::model {
namespace {

// This file's rows are weighed by a 0.5% spread.
measure::FlatSummary row(const std::string& variant, int lights, double pixels, int polygons,
                         double ms) {
  return test_rows::synthetic_row(variant, lights, static_cast<std::int64_t>(pixels), polygons, ms,
                                  {.relative_mad = 0.005});
}

double base_ms(int lights, double pixels, double polygons) {
  return 0.5 + 1e-6 * pixels + 2e-8 * lights * pixels + 1e-6 * lights * polygons;
}
double shadow_map_ms(int lights, double polygons) {
  return 0.1 * lights + 1e-5 * lights * polygons;
}

// `m` written to a models file and read back.
ModelsFile through_file(const ModelsFile& m) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("frameplan_models_" + std::to_string(::getpid()) + ".json"))
                               .string();
  write_models_file(m, path);
  ModelsFile back = read_models_file(path);
  std::filesystem::remove(path);
  return back;
}

std::vector<measure::FlatSummary> dataset() {
  std::vector<measure::FlatSummary> rows;
  for (int lights : {1, 2, 4, 8, 12, 16}) {
    for (int polygons : {599, 1628, 4136, 9664}) {
      for (double pixels : {320.0 * 180, 640.0 * 360}) {
        const double b = base_ms(lights, pixels, polygons);
        rows.push_back(row("frame.base", lights, pixels, polygons, b));
        rows.push_back(row("shadows.shadow_map", lights, pixels, polygons,
                           b + shadow_map_ms(lights, polygons)));
      }
    }
  }
  return rows;
}

TEST(Models, FitsBaseAndIncrementsAndPredictsHeldOutConfigurations) {
  const ModelsFile m = fit_models(dataset(), "synthetic");
  ASSERT_EQ(m.variants.count("frame.base"), 1u);
  ASSERT_EQ(m.variants.count("shadows.shadow_map"), 1u);
  const VariantModel& sm = m.variants.at("shadows.shadow_map");
  EXPECT_LT(sm.cv_lights.median_abs_rel_error, 0.01) << sm.fit.brief();
  EXPECT_LT(sm.cv_meshes.median_abs_rel_error, 0.01) << sm.fit.brief();
  EXPECT_EQ(sm.cv_lights.folds, 6);
  EXPECT_EQ(sm.cv_meshes.folds, 4);

  scene::SceneSpec spec;
  spec.width = 640;
  spec.height = 360;
  spec.mesh = "car";
  spec.dynamic_lights = 6;  // not a measured light count
  spec.effects[scene::Subsystem::kShadows] = {false, "shadow_map"};
  const FramePrediction p = predict_frame(m, spec);
  const double truth = base_ms(6, 640 * 360, 1628) + shadow_map_ms(6, 1628);
  EXPECT_NEAR(p.frame_ms, truth, truth * 0.01);
  EXPECT_LE(p.low_ms, p.frame_ms);
  EXPECT_GE(p.high_ms, p.frame_ms);
  ASSERT_EQ(p.parts.size(), 2u);
  EXPECT_TRUE(p.unmodelled.empty());
}

// Every candidate form is listed with its held-out errors, the chosen one once, first in
// its line and carrying the errors the variant reports (an increment's forms also over the
// base without its light passes, where that applies).
// Rows measured at a map size of their own (a map-size sweep) are a series of what
// accuracy costs in time, not evidence for the forms, which have no map-size term: the
// fit with them is the fit without them.
TEST(Models, LeaveOutRowsMeasuredAtAMapSizeOfTheirOwn) {
  std::vector<measure::FlatSummary> rows = dataset();
  const ModelsFile without = fit_models(rows, "synthetic");
  for (int size : {32, 4096}) {
    measure::FlatSummary r = rows[1];  // a shadow_map row
    ASSERT_EQ(r.configuration.variant, "shadows.shadow_map");
    r.configuration.config_key = "sized" + std::to_string(size);
    r.configuration.features_json = "{\"spec\":{\"shadow_map_size\":" + std::to_string(size) + "}}";
    r.summary.stats.median *= size == 32 ? 0.2 : 20.0;  // far from what the forms predict
    ASSERT_EQ(measure::swept_map_size(r.configuration), size);
    rows.push_back(r);
  }
  ModelsFile with = fit_models(rows, "synthetic");
  EXPECT_EQ(with.source_rows, without.source_rows);
  with.created_at = without.created_at;
  const auto text = [](const ModelsFile& m, const std::string& name) {
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("frameplan_sized_" + std::to_string(::getpid()) + name)).string();
    write_models_file(m, path);
    std::ifstream in(path);
    std::stringstream all;
    all << in.rdbuf();
    std::filesystem::remove(path);
    return all.str();
  };
  EXPECT_EQ(text(with, "a.json"), text(without, "b.json"));
  measure::ConfigurationRow plain;
  plain.features_json = "{\"spec\":{\"mesh\":\"car\"}}";
  EXPECT_FALSE(measure::swept_map_size(plain).has_value());
}

TEST(Models, SayWhichFormsWereTriedAndWhichWasChosen) {
  const ModelsFile m = fit_models(dataset(), "synthetic");
  for (const auto& [name, v] : m.variants) {
    ASSERT_GE(v.forms_tried.size(), static_cast<std::size_t>(v.candidates)) << name;
    EXPECT_LE(v.forms_tried.size(), 2u * static_cast<std::size_t>(v.candidates)) << name;
    int chosen = 0;
    for (const std::string& line : v.forms_tried) {
      if (line.size() < 9 || line.compare(line.size() - 9, 9, " (chosen)") != 0) continue;
      ++chosen;
      EXPECT_EQ(line.rfind(v.form + (v.replaces_base.empty() ? ":" : " over the base"), 0), 0u)
          << name << ": " << line;
      char errors[64];
      std::snprintf(errors, sizeof errors, "%.1f%% / %.1f%%",
                    100 * v.cv_lights.median_abs_rel_error, 100 * v.cv_lights.p95_abs_rel_error);
      EXPECT_NE(line.find(errors), std::string::npos) << name << ": " << line;
    }
    EXPECT_EQ(chosen, 1) << name;
  }
}

TEST(Models, FileRoundTrip) {
  const ModelsFile m = fit_models(dataset(), "synthetic");
  const ModelsFile back = through_file(m);
  ASSERT_EQ(back.variants.size(), m.variants.size());
  for (const auto& [name, v] : m.variants) {
    const VariantModel& b = back.variants.at(name);
    ASSERT_EQ(b.fit.theta.size(), v.fit.theta.size());
    for (std::size_t k = 0; k < v.fit.theta.size(); ++k) EXPECT_EQ(b.fit.theta[k], v.fit.theta[k]);
    EXPECT_EQ(b.fit.covariance, v.fit.covariance);
    EXPECT_EQ(b.form, v.form);
    EXPECT_EQ(b.on_base, v.on_base);
    EXPECT_EQ(b.noise.rows, v.noise.rows);
    EXPECT_EQ(b.noise.spread_median, v.noise.spread_median);
    EXPECT_EQ(b.worst, v.worst);
    EXPECT_EQ(b.by_group, v.by_group);
    EXPECT_FALSE(v.by_group.empty()) << name;
    EXPECT_EQ(b.forms_tried, v.forms_tried);
    EXPECT_EQ(b.cv_lights.coverage90, v.cv_lights.coverage90);
    EXPECT_EQ(b.cv_lights.coverage90_raw, v.cv_lights.coverage90_raw);
    EXPECT_EQ(b.fit.interval_scale, v.fit.interval_scale);
    EXPECT_EQ(b.fit.term_min, v.fit.term_min);
    EXPECT_EQ(b.fit.term_max, v.fit.term_max);
    EXPECT_EQ(v.fit.term_min.size(), v.fit.terms.size()) << name;
  }
  EXPECT_EQ(back.composition, m.composition);
  EXPECT_EQ(back.composition_evidence, m.composition_evidence);
  ASSERT_EQ(back.subsystems.size(), m.subsystems.size());
  for (const auto& [name, a] : m.subsystems) {
    const SubsystemAccuracy& b = back.subsystems.at(name);
    EXPECT_EQ(b.variants, a.variants);
    EXPECT_EQ(b.lights.predictions, a.lights.predictions);
    EXPECT_EQ(b.lights.median_abs_rel_error, a.lights.median_abs_rel_error);
    EXPECT_EQ(b.meshes.p95_abs_rel_error, a.meshes.p95_abs_rel_error);
    EXPECT_EQ(b.lights.clean_predictions, a.lights.clean_predictions);
    EXPECT_EQ(b.by_group, a.by_group);
  }
}

TEST(Models, RecordTheRowsLlvmpipeThreadsAndPinning) {
  std::vector<measure::FlatSummary> rows = dataset();
  for (measure::FlatSummary& r : rows) {
    r.machine.lp_num_threads = "0";
    r.machine.core_pinning = "0";
  }
  const ModelsFile m = fit_models(rows, "synthetic");
  EXPECT_EQ(m.lp_num_threads, "0");
  EXPECT_EQ(m.core_pinning, "0");
  EXPECT_NE(m.machine.find("LP_NUM_THREADS=0"), std::string::npos) << m.machine;
  const ModelsFile back = through_file(m);
  EXPECT_EQ(back.lp_num_threads, "0");
  EXPECT_EQ(back.core_pinning, "0");
  // Unset when measured: the machine says nothing about it, and the file keeps "".
  const ModelsFile unset = fit_models(dataset(), "synthetic");
  EXPECT_EQ(unset.lp_num_threads, "");
  EXPECT_EQ(unset.machine.find("LP_NUM_THREADS"), std::string::npos) << unset.machine;
}

// The rows' CPU and cores are kept, and a machine with another CPU or core count is told
// that the models' times are the other machine's; a file from before they were recorded
// (and the same machine) says nothing.
TEST(Models, RecordTheRowsCpuAndSayWhenThisMachineDiffers) {
  std::vector<measure::FlatSummary> rows = dataset();
  for (measure::FlatSummary& r : rows) {
    r.machine.cpu_model = "Reference CPU";
    r.machine.cores = 2;
  }
  const ModelsFile back = through_file(fit_models(rows, "synthetic"));
  EXPECT_EQ(back.cpu_model, "Reference CPU");
  EXPECT_EQ(back.cores, 2);
  measure::MachineInfo here;
  here.cpu_model = "Reference CPU";
  here.cores = 2;
  EXPECT_TRUE(machine_differences(back, here).empty());
  here.cpu_model = "Other CPU";
  here.cores = 16;
  const std::vector<std::string> d = machine_differences(back, here);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_NE(d[0].find("fitted on CPU \"Reference CPU\", this machine's is \"Other CPU\""),
            std::string::npos)
      << d[0];
  EXPECT_NE(d[1].find("fitted on 2 cores, this machine has 16"), std::string::npos) << d[1];
  ModelsFile old = back;
  old.cpu_model.clear();
  old.cores = 0;
  EXPECT_TRUE(machine_differences(old, here).empty());
}

// A grouping drawing the lights with cheaper light passes of its own (illumination low's
// Lambert-only passes in the reference dataset): the fit finds that it replaces the base's
// per-light shading, and a frame with it, alone or beside a shadow algorithm, composes
// from the base without that work.
TEST(Models, AVariantWithCheaperLightPassesReplacesTheBasesLightShading) {
  auto rows = dataset();
  auto cheap_ms = [](int lights, double pixels, double polygons) {
    // The base's per-light shading at 0.3e-8 ms per lit pixel instead of 2e-8: 6 lights
    // at 640x360 cost 3% less than the base frame.
    return 0.5 + 1e-6 * pixels + 0.3e-8 * lights * pixels + 1e-6 * lights * polygons;
  };
  for (int lights : {1, 2, 4, 8, 12, 16}) {
    for (double pixels : {320.0 * 180, 640.0 * 360}) {
      rows.push_back(row("illumination.high", lights, pixels, 1628, cheap_ms(lights, pixels, 1628)));
    }
  }
  const ModelsFile m = fit_models(rows, "synthetic");
  const VariantModel& v = m.variants.at("illumination.high");
  EXPECT_EQ(v.replaces_base, std::vector<std::string>{"lights*pixels"});
  EXPECT_TRUE(m.variants.at("shadows.shadow_map").replaces_base.empty());
  EXPECT_LT(v.cv_lights.p95_abs_rel_error, 0.01);
  scene::SceneSpec spec;
  spec.width = 640;
  spec.height = 360;
  spec.mesh = "car";
  spec.dynamic_lights = 6;
  spec.effects[scene::Subsystem::kIllumination] = {false, "high"};
  const double alone = cheap_ms(6, 640 * 360, 1628);
  ASSERT_LT(alone, 0.975 * base_ms(6, 640 * 360, 1628));
  EXPECT_NEAR(predict_frame(m, spec).frame_ms, alone, 0.01 * alone);
  spec.effects[scene::Subsystem::kShadows] = {false, "shadow_map"};
  const double with_shadows = alone + shadow_map_ms(6, 1628);
  EXPECT_NEAR(predict_frame(m, spec).frame_ms, with_shadows, 0.01 * with_shadows);
  // The file keeps it.
  const ModelsFile back = through_file(m);
  EXPECT_EQ(back.variants.at("illumination.high").replaces_base, v.replaces_base);
  EXPECT_NEAR(predict_frame(back, spec).frame_ms, with_shadows, 0.01 * with_shadows);
}

// The reference is measured twice, minutes apart: a configuration in several runs keeps
// its fastest median, so a row slowed by a stretch of a busy machine in one run does not
// move the fit, and the runs' disagreement is reported. Rows without a configuration key
// are each their own.
TEST(Models, RepeatedConfigurationsKeepTheFastestRunAndReportTheDisagreement) {
  std::vector<measure::FlatSummary> once = dataset();
  for (std::size_t i = 0; i < once.size(); ++i) once[i].configuration.config_key = "c" + std::to_string(i);
  std::vector<measure::FlatSummary> twice = once;
  for (std::size_t i = 0; i < once.size(); ++i) {
    measure::FlatSummary again = once[i];
    again.run.run_key = "second";
    // Every fourth base row (the dataset alternates base and shadow_map rows) ran 30% slow
    // the second time, everything else 1% slow.
    again.summary.stats.median *= i % 8 == 0 ? 1.3 : 1.01;
    twice.push_back(again);
  }
  const ModelsFile a = fit_models(once, "once");
  const ModelsFile b = fit_models(twice, "twice");
  EXPECT_EQ(b.source_rows, a.source_rows);
  for (const auto& [name, m] : a.variants) {
    const VariantModel& n = b.variants.at(name);
    ASSERT_EQ(n.fit.theta.size(), m.fit.theta.size()) << name;
    for (std::size_t k = 0; k < m.fit.theta.size(); ++k) {
      EXPECT_NEAR(n.fit.theta[k], m.fit.theta[k], 1e-6 * (m.fit.theta[k] + 1e-9)) << name;
    }
  }
  const NoiseFloor& noise = b.variants.at("frame.base").noise;
  EXPECT_EQ(noise.repeated, noise.rows);
  EXPECT_NEAR(noise.repeat_median, 0.01, 1e-9);
  EXPECT_NEAR(noise.repeat_p95, 0.3, 1e-9);
  EXPECT_EQ(a.variants.at("frame.base").noise.repeated, 0);
  // Without keys (synthetic or imported rows) nothing is merged.
  std::vector<measure::FlatSummary> keyless = dataset();
  const std::size_t n = keyless.size();
  for (std::size_t i = 0; i < n; ++i) keyless.push_back(keyless[i]);
  EXPECT_EQ(fit_models(keyless, "keyless").source_rows, 2 * a.source_rows);
}

// Rows measured with `bench --pin-fastest` say so in their features (cpus.pinned, the CPU
// chosen; -1 when the harness had one CPU or was not asked); the noise floor counts the
// kept rows that were, and the models file keeps the count.
TEST(Models, CountTheRowsDrawnPinnedToTheFastestCpu) {
  std::vector<measure::FlatSummary> rows = dataset();
  int base_pinned = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const int pinned = i % 3 == 0 ? static_cast<int>(i % 2) : -1;
    rows[i].configuration.features_json =
        R"({"cpus":{"frames":{"0":6},"pinned":)" + std::to_string(pinned) + R"(,"probe_ms":{}}})";
    if (rows[i].configuration.variant == "frame.base" && pinned >= 0) ++base_pinned;
  }
  rows.front().configuration.features_json = "{\"pinned\": not json";  // counted as not pinned
  if (rows.front().configuration.variant == "frame.base") --base_pinned;
  ASSERT_GT(base_pinned, 0);
  const ModelsFile m = fit_models(rows, "pinned");
  EXPECT_EQ(m.variants.at("frame.base").noise.pinned_rows, base_pinned);
  EXPECT_EQ(through_file(m).variants.at("frame.base").noise.pinned_rows, base_pinned);
  EXPECT_EQ(fit_models(dataset(), "unpinned").variants.at("frame.base").noise.pinned_rows, 0);
}

TEST(Models, BadModelsFileNamesThePath) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("frameplan_badmodels_" + std::to_string(::getpid()) + ".json"))
                               .string();
  std::ofstream(path) << R"({"format": "frameplan-models", "machine_key": "m",
    "variants": {"frame.base": {"form": "x", "status": "ok",
      "terms": [{"term": "lights", "ms_per_unit": -1}], "covariance": [0],
      "residual_scale": 1, "degrees_of_freedom": 3, "relative_floor": 0.02}}})";
  try {
    read_models_file(path);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("variants.frame.base.terms"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove(path);
}

TEST(Models, BadFittedRangeNamesThePath) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("frameplan_badrange_" + std::to_string(::getpid()) + ".json"))
                               .string();
  std::ofstream(path) << R"({"format": "frameplan-models", "machine_key": "m",
    "variants": {"frame.base": {"form": "x", "status": "ok",
      "terms": [{"term": "lights", "ms_per_unit": 1, "fitted_range": [4, 1]}], "covariance": [0],
      "residual_scale": 1, "degrees_of_freedom": 3, "relative_floor": 0.02}}})";
  try {
    read_models_file(path);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("variants.frame.base.terms"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fitted_range"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(Models, NegativeCoresNamesThePath) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("frameplan_badcores_" + std::to_string(::getpid()) + ".json"))
                               .string();
  std::ofstream(path) << R"({"format": "frameplan-models", "machine_key": "m", "cores": -2,
    "variants": {}})";
  try {
    read_models_file(path);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": cores:"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

// The rows' heap policy (measure/heap.h) travels into the models, so validate and report
// can render their real runs the same way; a file without it reads as the default, and a
// value that is neither names its path.
TEST(Models, RecordTheRowsHeapPolicy) {
  std::vector<measure::FlatSummary> rows = dataset();
  EXPECT_EQ(through_file(fit_models(rows, "synthetic")).heap, "");
  for (measure::FlatSummary& r : rows) r.machine.heap = "resident";
  const ModelsFile back = through_file(fit_models(rows, "synthetic"));
  EXPECT_EQ(back.heap, "resident");
  EXPECT_NE(back.machine.find("heap resident"), std::string::npos) << back.machine;

  const std::string path = (std::filesystem::temp_directory_path() /
                            ("frameplan_badheap_" + std::to_string(::getpid()) + ".json"))
                               .string();
  std::ofstream(path) << R"({"format": "frameplan-models", "machine_key": "m", "heap": "huge",
    "variants": {}})";
  try {
    read_models_file(path);
    ADD_FAILURE() << "a heap of \"huge\" was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": heap: expected"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove(path);
}

TEST(Models, NoBaseRowsIsAClearError) {
  auto rows = dataset();
  std::erase_if(rows, [](const auto& r) { return r.configuration.variant == "frame.base"; });
  EXPECT_THROW(fit_models(rows, "synthetic"), std::invalid_argument);
}

// A variant measured at one configuration only, and one measured faster than the base
// frame everywhere (a negative increment): both fit, say what they did, and predict a
// finite, non-negative cost; there is nothing to hold out for the single point.
TEST(Models, OnePointVariantAndNegativeIncrementsStayFiniteAndNonNegative) {
  auto rows = dataset();
  rows.push_back(row("shadows.mccool", 4, 640 * 360, 1628, base_ms(4, 640 * 360, 1628) + 3));
  for (int lights : {1, 4, 16}) {
    rows.push_back(row("shadows.depth_fail", lights, 320 * 180, 599,
                       0.8 * base_ms(lights, 320 * 180, 599)));
  }
  const ModelsFile m = fit_models(rows, "synthetic");
  const VariantModel& one = m.variants.at("shadows.mccool");
  ASSERT_TRUE(one.fit.usable()) << one.fit.brief();
  EXPECT_EQ(one.fit.rows_used, 1);
  EXPECT_FALSE(one.fit.notes.empty());
  EXPECT_EQ(one.cv_lights.folds, 0);
  EXPECT_EQ(one.cv_meshes.folds, 0);
  const VariantModel& neg = m.variants.at("shadows.depth_fail");
  ASSERT_TRUE(neg.fit.usable()) << neg.fit.brief();
  for (double t : neg.fit.theta) EXPECT_GE(t, 0);
  scene::SceneSpec spec;
  spec.width = 320;
  spec.height = 180;
  spec.mesh = "tiger";
  spec.dynamic_lights = 4;
  for (const char* v : {"mccool", "depth_fail"}) {
    spec.effects[scene::Subsystem::kShadows] = {false, v};
    const FramePrediction p = predict_frame(m, spec);
    ASSERT_EQ(p.parts.size(), 2u);
    EXPECT_TRUE(std::isfinite(p.frame_ms) && std::isfinite(p.low_ms) && std::isfinite(p.high_ms));
    EXPECT_GE(p.parts[1].cost.frame_ms, 0) << v;
    EXPECT_GE(p.parts[1].cost.low_ms, 0) << v;
    EXPECT_GE(p.frame_ms, p.parts[0].cost.frame_ms) << v;
  }
}

TEST(Plan, PicksWhatFitsAndFindsCapacity) {
  const ModelsFile m = fit_models(dataset(), "synthetic");
  scene::SceneSpec spec;
  spec.width = 640;
  spec.height = 360;
  spec.mesh = "battleship";
  spec.dynamic_lights = 4;
  spec.effects[scene::Subsystem::kShadows] = {true, ""};
  // Budget between the base frame and base + shadow_map: shadow_map does not fit.
  const double base = base_ms(4, 640 * 360, 9664);
  const double with = base + shadow_map_ms(4, 9664);
  const double fps = 1000.0 / (0.5 * (base + with));
  const Plan p = plan_frame(m, spec, fps);
  ASSERT_EQ(p.subsystems.size(), 1u);
  EXPECT_FALSE(p.subsystems[0].fits);
  // A GPU three times as fast makes it fit.
  Scaling fast;
  fast.gpu_speed = 3;
  const Plan q = plan_frame(m, spec, fps, Composition::kSum, fast);
  EXPECT_TRUE(q.subsystems[0].fits);
  EXPECT_EQ(q.subsystems[0].variant, "shadow_map");
  // Capacity: the largest light count under shadow_map meets the budget, one more does not.
  long long lights = -2;
  for (const auto& l : q.limits) {
    if (l.variant == "shadows.shadow_map" && l.quantity == "lights") {
      lights = l.largest;
      EXPECT_FALSE(l.at_maximum);
    }
    // No model here grows with the particle count: it fits at the spec's maximum, which
    // is said as such rather than given as a limit.
    if (l.quantity == "particles") {
      EXPECT_TRUE(l.at_maximum) << l.variant;
      EXPECT_EQ(l.largest, scene::kMaxParticles) << l.variant;
    }
  }
  ASSERT_GT(lights, 4);
  std::map<scene::Subsystem, std::string> v = {{scene::Subsystem::kShadows, "shadow_map"}};
  scene::SceneSpec at = spec;
  at.dynamic_lights = static_cast<int>(lights);
  EXPECT_LE(predict_frame(m, at, v, Composition::kSum, fast).frame_ms, q.budget_ms);
  at.dynamic_lights = static_cast<int>(lights + 1);
  EXPECT_GT(predict_frame(m, at, v, Composition::kSum, fast).frame_ms, q.budget_ms);
}

// The GPU physics step gets cheaper where one more body doubles its grid table
// (work_features.h gpu_grid_buckets): the frame's cost is not monotone in the objects, and
// the capacity search still finds the largest count that fits, past the drop.
TEST(Plan, FindsCapacityPastTheGpuGridTablesDoubling) {
  auto rows = dataset();
  auto step_ms = [](int n) {
    const double buckets = static_cast<double>(gpu_grid_buckets(n));
    return 0.05 + 5e-4 * n + 5e-5 * buckets + 1e-3 * n * n / buckets;
  };
  for (int n : {25, 50, 100, 125, 250, 500, 1000, 2000, 4000}) {
    rows.push_back(test_rows::synthetic_row("physics.gpu.off", 1, 1920 * 1080, 4136LL * n,
                                            step_ms(n), {.objects = n, .relative_mad = 0.005}));
  }
  const ModelsFile m = fit_models(rows, "synthetic");
  const VariantModel& gpu = m.variants.at("physics.gpu.off");
  ASSERT_TRUE(gpu.fit.usable()) << gpu.fit.brief();
  EXPECT_NE(gpu.form.find("hashed grid"), std::string::npos) << gpu.form;
  scene::SceneSpec spec;
  spec.width = 32;
  spec.height = 18;
  spec.mesh = "tiger";
  spec.dynamic_lights = 1;
  spec.objects = 100;
  spec.effects[scene::Subsystem::kPhysics] = {false, "gpu.off"};
  auto frame_at = [&](int n) {
    scene::SceneSpec s = spec;
    s.objects = n;
    return predict_frame(m, s).frame_ms;
  };
  ASSERT_LT(frame_at(1025), frame_at(1024));  // the drop, in the whole frame
  // A budget that 1025 objects meet and 1024 do not.
  const double budget = 0.5 * (frame_at(1024) + frame_at(1025));
  const Plan p = plan_frame(m, spec, 1000.0 / budget);
  long long objects = -2;
  for (const auto& l : p.limits) {
    if (l.variant == "physics.gpu.off" && l.quantity == "objects") objects = l.largest;
  }
  ASSERT_GT(objects, 1024);
  EXPECT_LE(frame_at(static_cast<int>(objects)), p.budget_ms);
  EXPECT_GT(frame_at(static_cast<int>(objects) + 1), p.budget_ms);
  EXPECT_LT(objects, 2048);
}

}  // namespace
}  // namespace frameplan::model
