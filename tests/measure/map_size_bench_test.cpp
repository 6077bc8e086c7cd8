// The map-size sweep end to end on the real renderer: a sweep file with the
// shadow_map_size axis and "accuracy": true, run by run_bench into a real SQLite file,
// stores each configuration's frame time with its shadow IoU beside it; a size the
// algorithm cannot take is refused before anything is measured, naming the value in the
// file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>

#include "frameplan/measure/bench.h"
#include "frameplan/measure/frame_harness.h"
#include "frameplan/measure/perf_db.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::measure {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("frameplan_mapsize_" + std::to_string(::getpid()));
  TempDir() {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = (path / name).string();
    std::ofstream(p) << text;
    return p;
  }
};

std::string sweep_text(const std::string& variants, const std::string& sizes, const std::string& extra = "") {
  return R"({"name": "sized", "base": {"caster_distance": 20, "mesh": "car"},
    "axes": {"variant": [)" + variants + R"(], "lights": [1], "resolution": [[320, 180]],
             "shadow_map_size": [)" + sizes + R"(]},
    "accuracy": true,
    "repetition": {"warmup_frames": 1, "min_frames": 3, "max_frames": 3})" + extra + "}";
}

TEST(MapSizeSweep, AMapSizeTheAlgorithmCannotTakeIsRefusedNamingTheValue) {
  TempDir dir;
  const auto refused = [&](const std::string& text, const std::string& path, const std::string& fragment) {
    const Sweep sweep = load_sweep(dir.write("bad.json", text));
    try {
      check_sweep(sweep);
      FAIL() << "accepted " << text;
    } catch (const scene::SpecError& e) {
      EXPECT_EQ(e.json_path(), path) << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
    }
  };
  refused(sweep_text(R"("shadows.depth_fail")", "512"), "axes.shadow_map_size[0]", "depth_fail has no map");
  refused(sweep_text(R"("shadows.thakur")", "256, 2048"), "axes.shadow_map_size[1]", "thakur_table_size must be");
  refused(sweep_text(R"("shadows.mccool")", "512"), "axes.shadow_map_size[0]", "mccool_map_size must be");
  refused(sweep_text(R"("shadows.shadow_map")", "100"), "axes.shadow_map_size[0]", "power of two");
  refused(sweep_text(R"("shading.high")", "512"), "axes.shadow_map_size[0]", "draws no shadow");
  // run_bench checks too, and writes no database when it refuses.
  const Sweep bad = load_sweep(dir.write("bad.json", sweep_text(R"("shadows.depth_fail")", "512")));
  BenchOptions o;
  o.db_path = (dir.path / "refused.sqlite").string();
  std::ostringstream progress;
  EXPECT_THROW(run_bench(bad, o, progress), scene::SpecError);
  EXPECT_FALSE(fs::exists(o.db_path));
  // The frame harness refuses a spec that sizes an algorithm without a map.
  scene::SceneSpec spec = scene::parse_scene(R"({"resolution": [64, 36], "mesh": "car",
      "effects": {"shadows": "depth_fail"}, "shadow_map_size": 512})", "spec.json");
  HarnessOptions h;
  h.repetition.min_frames = h.repetition.max_frames = 1;
  try {
    measure_configuration(spec, h);
    FAIL() << "depth_fail took a map size";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("shadow_map_size"), std::string::npos) << e.what();
  }
}

TEST(MapSizeSweep, BenchStoresTheShadowIouBesideEachSizesFrameTime) {
  TempDir dir;
  const Sweep sweep = load_sweep(dir.write("sized.json", sweep_text(R"("shadows.shadow_map", "shadows.thakur")", "16, 512")));
  ASSERT_EQ(sweep.configurations.size(), 4u);
  BenchOptions o;
  o.db_path = (dir.path / "sized.sqlite").string();
  std::ostringstream progress;
  const BenchReport r = run_bench(sweep, o, progress);
  ASSERT_EQ(r.measured, 4) << progress.str();
  EXPECT_NE(progress.str().find("shadow IoU"), std::string::npos) << progress.str();
  const PerfDb db = PerfDb::open(o.db_path, PerfDb::Mode::kReadOnly);
  // (variant, size) -> metric -> median
  std::map<std::pair<std::string, int>, std::map<std::string, double>> by;
  for (const FlatSummary& s : db.summaries()) {
    const std::optional<int> size = swept_map_size(s.configuration);
    ASSERT_TRUE(size.has_value()) << s.configuration.features_json;
    by[{s.configuration.variant, *size}][s.summary.metric] = s.summary.stats.median;
    if (s.summary.metric == "shadow_iou") {
      EXPECT_EQ(s.summary.stats.count, 3);  // three frames of the swing
      const nlohmann::json f = nlohmann::json::parse(s.configuration.features_json);
      ASSERT_TRUE(f.contains("accuracy")) << f.dump();
      EXPECT_EQ(f["accuracy"]["frames"].size(), 3u);
      EXPECT_EQ(f["spec"]["shadow_map_size"], *size);
    }
  }
  ASSERT_EQ(by.size(), 4u);
  for (const auto& [key, metrics] : by) {
    for (const char* m : {"frame_ms", "shadow_iou", "shadow_recall", "shadow_iou_min"}) {
      ASSERT_EQ(metrics.count(m), 1u) << key.first << " " << key.second << " " << m;
    }
    EXPECT_GT(metrics.at("frame_ms"), 0.0);
    for (const char* m : {"shadow_iou", "shadow_recall", "shadow_iou_min"}) {
      EXPECT_GE(metrics.at(m), 0.0) << m;
      EXPECT_LE(metrics.at(m), 1.0) << m;
    }
    EXPECT_LE(metrics.at("shadow_iou_min"), metrics.at("shadow_iou") + 1e-12);
  }
  // The size is what was drawn: a 16-texel map or table loses shadow edges a 512 one
  // places (at 320x180 a texel of 16 spans many pixels of the shadow's edge).
  for (const char* v : {"shadows.shadow_map", "shadows.thakur"}) {
    const double small = by[std::make_pair(std::string(v), 16)]["shadow_iou"];
    const double large = by[std::make_pair(std::string(v), 512)]["shadow_iou"];
    EXPECT_LT(small + 0.05, large) << v;
    EXPECT_GT(large, 0.9) << v;
  }
}

}  // namespace
}  // namespace frameplan::measure
