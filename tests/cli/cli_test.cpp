// Runs the real frameplan executable and pins what a user sees: exit statuses (0 ok,
// 1 failed, 2 bad input), messages naming file and JSON path, --json documents.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>
#include <string>
#include <utility>

#include "frameplan/measure/heap.h"
#include "../skip_under_sanitizers.h"

namespace {

struct Result {
  int status = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// `env`: a prefix for the shell, e.g. "env -u LP_NUM_THREADS" or "LP_NUM_THREADS=1".
Result run(const std::string& args, const std::string& env = "") {
  const std::string err_file =
      (std::filesystem::temp_directory_path() / ("frameplan_cli_err_" + std::to_string(::getpid())))
          .string();
  const std::string command =
      env + " " + std::string(FRAMEPLAN_BIN) + " " + args + " 2>" + err_file + " </dev/null";
  Result r;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer;
  std::size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    r.out.append(buffer.data(), n);
  const int raw = ::pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream err(err_file);
  r.err.assign(std::istreambuf_iterator<char>(err), {});
  std::filesystem::remove(err_file);
  return r;
}

const std::string kData = std::string(FRAMEPLAN_SOURCE_DIR) + "/data";


TEST(Cli, VersionNamesTheGitRevision) {
  const Result r = run("--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("frameplan "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(git "), std::string::npos) << r.out;
}

TEST(Cli, HelpListsWorkingSubcommands) {
  const Result r = run("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("scene"), std::string::npos) << r.out;
}

TEST(Cli, NoSubcommandIsAUsageError) { EXPECT_EQ(run("").status, 2); }

TEST(Cli, UnknownFlagIsAUsageError) { EXPECT_EQ(run("scene check --frobnicate").status, 2); }

TEST(Cli, SceneCheckAcceptsShippedScenes) {
  const Result r = run("scene check " + kData + "/scenes/*.json");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("reference_room.json: ok"), std::string::npos) << r.out;
  // scripts/measure_beyond_sweeps.sh's scenes and its ruler.
  const Result beyond = run("scene check " + kData + "/scenes/beyond/*.json");
  EXPECT_EQ(beyond.status, 0) << beyond.err;
  EXPECT_NE(beyond.out.find("ruler.json: ok"), std::string::npos) << beyond.out;
}

TEST(Cli, SceneCheckJsonIsOneDocument) {
  const Result r = run("scene check --json " + kData + "/scenes/reference_room.json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json doc = nlohmann::json::parse(r.out);
  ASSERT_TRUE(doc.is_array());
  ASSERT_EQ(doc.size(), 1u);
  EXPECT_EQ(doc[0]["features"]["pixels"], 1920 * 1080);
  EXPECT_EQ(doc[0]["features"]["polygons"], 9664);
  EXPECT_EQ(doc[0]["features"]["subsystems"]["shadows"], "auto");
}

// The layout's estimates the cost models read: the objects in view, and the shadow
// volumes only where the spec calls for shadows (scene/layout.h).
TEST(Cli, SceneCheckShowsTheLayoutsEstimates) {
  const Result r = run("scene check --json " + kData + "/scenes/reference_room.json " + kData +
                       "/scenes/physics_particles.json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc.size(), 2u);
  const nlohmann::json& shadows = doc[0]["features"];
  EXPECT_EQ(shadows["visible_objects"], 1.0);
  EXPECT_GT(shadows["object_pixels"].get<double>(), 0.0);
  EXPECT_GT(shadows["volume_pixels"].get<double>(), 0.0);
  EXPECT_GT(shadows["volume_span_px"].get<double>(), 0.0);
  EXPECT_GE(shadows["cube_faces"].get<double>(), 1.0);  // one light, one caster
  EXPECT_GT(shadows["cube_texels"].get<double>(), 0.0);
  const nlohmann::json& none = doc[1]["features"];  // physics and particles, no shadows
  EXPECT_GT(none["visible_objects"].get<double>(), 1.0);
  EXPECT_LT(none["visible_objects"].get<double>(), 125.0);
  EXPECT_EQ(none["volume_pixels"], 0.0);
  EXPECT_EQ(none["volume_span_px"], 0.0);
  EXPECT_EQ(none["cube_faces"], 0.0);
  const Result text = run("scene check " + kData + "/scenes/reference_room.json");
  EXPECT_NE(text.out.find("shadow volumes"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("cube maps"), std::string::npos) << text.out;
}

TEST(Cli, SceneLayoutGivesEachLightsPlaceAndEstimates) {
  const Result r = run("scene layout --json " + kData + "/scenes/many_dynamic_far.json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json doc = nlohmann::json::parse(r.out);
  const nlohmann::json spec =
      nlohmann::json::parse(std::ifstream(kData + "/scenes/many_dynamic_far.json"));
  ASSERT_EQ(doc["lights"].size(), spec["lights"]["static"].get<std::size_t>() +
                                      spec["lights"]["dynamic"].get<std::size_t>());
  EXPECT_EQ(doc["objects"], spec["objects"]);
  for (const nlohmann::json& l : doc["lights"]) {
    ASSERT_EQ(l["position"].size(), 3u);
    EXPECT_GE(l["volume_fill"].get<double>(), 0.0);
    EXPECT_GE(l["volume_span_px"].get<double>(), 0.0);
    // Each of the objects is in one to six faces of the light's cube map.
    EXPECT_GE(l["cube_faces"].get<double>(), spec["objects"].get<double>());
    EXPECT_LE(l["cube_faces"].get<double>(), 6 * spec["objects"].get<double>());
    EXPECT_GT(l["cube_texels"].get<double>(), 0.0);
  }
  // The lights move: another frame, other places for the dynamic ones.
  const nlohmann::json later = nlohmann::json::parse(
      run("scene layout --json --frame 60 " + kData + "/scenes/many_dynamic_far.json").out);
  bool moved = false;
  for (std::size_t i = 0; i < doc["lights"].size(); ++i) {
    if (doc["lights"][i]["dynamic"].get<bool>() &&
        doc["lights"][i]["position"] != later["lights"][i]["position"]) {
      moved = true;
    }
  }
  EXPECT_TRUE(moved);
  EXPECT_EQ(run("scene layout /nonexistent/x.json").status, 2);
  EXPECT_EQ(run("scene layout --frame -1 " + kData + "/scenes/many_dynamic_far.json").status, 2);
}

class BadSpec : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("frameplan_bad_" + std::to_string(::getpid()) + ".json"))
                .string();
    std::ofstream(path_) << R"({"lights": {"static": 0, "dynamic": -3}})";
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::string path_;
};

TEST_F(BadSpec, ExitsTwoNamingFileAndJsonPath) {
  const Result r = run("scene check " + path_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(path_), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("lights.dynamic"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST_F(BadSpec, OneBadFileAmongGoodOnesStillExitsTwo) {
  const Result r = run("scene check " + kData + "/scenes/reference_room.json " + path_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("reference_room.json: ok"), std::string::npos);
  EXPECT_NE(r.err.find("lights.dynamic"), std::string::npos);
}

TEST_F(BadSpec, JsonReportsTheErrorPath) {
  const Result r = run("scene check --json " + path_);
  EXPECT_EQ(r.status, 2);
  const nlohmann::json doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc[0]["ok"], false);
  EXPECT_EQ(doc[0]["error"]["path"], "lights.dynamic");
}

TEST(Cli, MissingSceneFileExitsTwo) {
  const Result r = run("scene check /nonexistent/x.json");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/nonexistent/x.json"), std::string::npos) << r.err;
}

}  // namespace

class DbCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("frameplan_dbcli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    std::ofstream(p("bm.json")) << R"({"context": {"num_cpus": 2}, "benchmarks": [
      {"name": "BM_A/1", "run_type": "iteration", "iterations": 5, "real_time": 3,
       "cpu_time": 3, "time_unit": "us"},
      {"name": "BM_A/1", "run_type": "iteration", "iterations": 5, "real_time": 4,
       "cpu_time": 4, "time_unit": "us"}]})";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string p(const std::string& name) const { return (dir_ / name).string(); }
  // A one-configuration sweep (frame.base, car, 1 light, 64x36) as p(name + ".json").
  std::string tiny_sweep(const std::string& name) const {
    std::ofstream(p(name + ".json")) << R"({"name": ")" << name << R"(", "axes": {"lights": [1],
      "mesh": ["car"], "resolution": [[64, 36]]},
      "repetition": {"warmup_frames": 1, "min_frames": 6, "max_frames": 6}})";
    return p(name + ".json");
  }
  // `frameplan bench --sweep sweep --db p(db) <flags>`, exported as CSV: its header and
  // first row.
  std::pair<std::string, std::string> bench_first_row(const std::string& sweep,
                                                      const std::string& db,
                                                      const std::string& flags) const {
    const Result r = run("bench --sweep " + sweep + " --db " + p(db + ".sqlite") + flags);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(run("db export " + p(db + ".sqlite") + " --csv " + p(db + ".csv")).status, 0);
    std::ifstream in(p(db + ".csv"));
    std::string header, row;
    std::getline(in, header);
    std::getline(in, row);
    return {header, row};
  }
  std::filesystem::path dir_;
};

TEST_F(DbCli, ImportExportMergeInfo) {
  ASSERT_EQ(run("db import " + p("a.sqlite") + " --benchmark-json " + p("bm.json")).status, 0);
  ASSERT_EQ(run("db export " + p("a.sqlite") + " --csv " + p("a.csv")).status, 0);
  ASSERT_EQ(run("db import " + p("b.sqlite") + " --csv " + p("a.csv")).status, 0);
  const Result merged = run("db merge " + p("a.sqlite") + " " + p("b.sqlite") + " --out " +
                            p("c.sqlite") + " --json");
  ASSERT_EQ(merged.status, 0) << merged.err;
  // b holds a's run (same run key) without samples: its configuration is a duplicate.
  EXPECT_EQ(nlohmann::json::parse(merged.out)["configurations_added"], 1);
  const Result info = run("db info --json " + p("c.sqlite"));
  ASSERT_EQ(info.status, 0) << info.err;
  const auto doc = nlohmann::json::parse(info.out);
  EXPECT_EQ(doc["configurations"], 1);
  EXPECT_EQ(doc["samples"], 2);
}

TEST_F(DbCli, BadCsvExitsTwoAndNamesTheLine) {
  std::ofstream(p("bad.csv")) << "machine_key,cpu_model\n";
  const Result r = run("db import " + p("a.sqlite") + " --csv " + p("bad.csv"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(p("bad.csv") + ":1:"), std::string::npos) << r.err;
}

TEST_F(DbCli, MergeIntoExistingFileExitsTwo) {
  ASSERT_EQ(run("db import " + p("a.sqlite") + " --benchmark-json " + p("bm.json")).status, 0);
  const Result r = run("db merge " + p("a.sqlite") + " --out " + p("a.sqlite"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("already exists"), std::string::npos) << r.err;
}

TEST_F(DbCli, ImportNeedsASource) {
  EXPECT_EQ(run("db import " + p("a.sqlite")).status, 2);
  EXPECT_FALSE(std::filesystem::exists(p("a.sqlite")));
}

// frameplan fit --residuals: every held-out prediction of the chosen forms, one CSV row
// each, agreeing with the errors the fit reports. Fitted from the reference dataset's base
// frame and shadow_map rows (a few seconds).
TEST_F(DbCli, FitWritesEveryHeldOutPrediction) {
  {
    std::ifstream in(kData + "/perf/84017e46351272e3/reference.csv");
    std::ofstream out(p("part.csv"));
    std::string line;
    std::getline(in, line);
    out << line << "\n";
    while (std::getline(in, line)) {
      const bool wanted = line.find("variant=frame.base;") != std::string::npos ||
                          line.find("variant=shadows.shadow_map;") != std::string::npos;
      if (wanted && line.find(",frame_ms,") != std::string::npos) out << line << "\n";
    }
  }
  ASSERT_EQ(run("db import " + p("part.sqlite") + " --csv " + p("part.csv")).status, 0);
  // A path in no directory is refused before fitting: no models file either.
  const Result bad = run("fit --db " + p("part.sqlite") + " --out " + p("m.json") +
                         " --residuals " + p("none/r.csv"));
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("no such directory"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(p("m.json")));

  const Result r = run("fit --db " + p("part.sqlite") + " --out " + p("m.json") +
                       " --residuals " + p("r.csv") + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  std::ifstream in(p("r.csv"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "variant,hold_out,group,config_key,measured_ms,predicted_ms,base_ms,error,inside90");
  std::map<std::string, std::vector<double>> errors;  // by variant and hold-out
  std::map<std::string, int> inside;
  while (std::getline(in, line)) {
    // The config key is quoted and holds no comma; the rest are plain fields.
    const std::size_t q0 = line.find('"'), q1 = line.find('"', q0 + 1);
    ASSERT_NE(q1, std::string::npos) << line;
    std::vector<std::string> head, tail;
    std::stringstream h(line.substr(0, q0)), t(line.substr(q1 + 2));
    for (std::string f; std::getline(h, f, ',');) head.push_back(f);
    for (std::string f; std::getline(t, f, ',');) tail.push_back(f);
    ASSERT_EQ(head.size(), 3u) << line;
    ASSERT_EQ(tail.size(), 5u) << line;
    const std::string key = line.substr(q0 + 1, q1 - q0 - 1);
    const std::string& variant = head[0];
    EXPECT_NE(key.find("variant=" + variant + ";"), std::string::npos) << line;
    EXPECT_TRUE(head[1] == "lights" || head[1] == "mesh") << line;
    EXPECT_EQ(head[2].rfind(head[1] == "lights" ? "lights=" : "mesh=", 0), 0u) << line;
    const double measured = std::stod(tail[0]), predicted = std::stod(tail[1]);
    const double base = std::stod(tail[2]), error = std::stod(tail[3]);
    EXPECT_GT(measured, 0) << line;
    EXPECT_GT(predicted, 0) << line;
    EXPECT_NEAR(error, (predicted - measured) / measured, 1e-4) << line;
    // The base frame is a whole model; shadow_map's prediction is the base's plus its own.
    if (variant == "frame.base") {
      EXPECT_EQ(base, 0) << line;
    } else {
      EXPECT_GT(base, 0) << line;
      EXPECT_LT(base, predicted) << line;
    }
    errors[variant + " " + head[1]].push_back(std::fabs(error));
    inside[variant + " " + head[1]] += tail[4] == "1" ? 1 : 0;
  }
  ASSERT_EQ(errors.size(), 4u);
  for (const char* variant : {"frame.base", "shadows.shadow_map"}) {
    for (const char* how : {"lights", "meshes"}) {
      const auto& reported = doc["variants"][variant]["heldout_" + std::string(how)];
      std::vector<double>& e = errors[std::string(variant) + " " +
                                      (std::string(how) == "lights" ? "lights" : "mesh")];
      ASSERT_EQ(static_cast<int>(e.size()), reported["predictions"].get<int>()) << variant << how;
      std::sort(e.begin(), e.end());
      const double pos = 0.5 * static_cast<double>(e.size() - 1);
      const auto lo = static_cast<std::size_t>(pos);
      const double median = e[lo] + (pos - lo) * (e[std::min(lo + 1, e.size() - 1)] - e[lo]);
      EXPECT_NEAR(median, reported["median_abs_rel_error"].get<double>(), 2e-4)
          << variant << " " << how;
      const int in90 = inside[std::string(variant) + " " +
                              (std::string(how) == "lights" ? "lights" : "mesh")];
      EXPECT_NEAR(in90 / static_cast<double>(e.size()), reported["coverage90"].get<double>(),
                  1e-9)
          << variant << " " << how;
    }
  }
}

// frameplan select: the thesis's shadow table (T4.2) on the shipped scenes.
TEST(SelectCli, ShadowsFollowTableFourTwo) {
  struct Case {
    const char* scene;
    const char* variant;
  } cases[] = {
      {"reference_room.json", "chan_durand"},   // 1 dynamic light, casters near
      {"static_lights.json", "octree_sse"},     // static lights only
      {"many_dynamic_far.json", "shadow_map"},  // 13 dynamic, casters far
  };
  for (const Case& c : cases) {
    const Result r = run("select --json --scene " + kData + "/scenes/" + c.scene +
                         " --facts gpu_load=0.5,others_need_resources=0");
    ASSERT_EQ(r.status, 0) << c.scene << ": " << r.err;
    const auto doc = nlohmann::json::parse(r.out);
    ASSERT_GE(doc["selections"].size(), 1u);
    EXPECT_EQ(doc["selections"][0]["subsystem"], "shadows");
    EXPECT_EQ(doc["selections"][0]["variant"], c.variant) << c.scene;
  }
}

TEST(SelectCli, FixedVariantsAreReportedNotSelected) {
  const Result r = run("select --json --scene " + kData + "/scenes/many_dynamic_far.json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["selections"].size(), 2u);
  EXPECT_EQ(doc["selections"][1]["subsystem"], "shading");
  EXPECT_EQ(doc["selections"][1]["variant"], "high");
  EXPECT_EQ(doc["selections"][1]["source"], "spec");
}

// Without the models nothing gives the load facts: one message naming every missing
// fact, the subsystems that need it and the sources tried.
TEST(SelectCli, MissingLoadFactsExitTwoAndNameThem) {
  const Result r = run("select --no-models --scene " + kData + "/scenes/every_subsystem.json");
  EXPECT_EQ(r.status, 2);
  for (const char* fact : {"gpu_load, needed by shading, illumination, reflection, physics, particles, post",
                           "cpu_load", "cpu_can_help", "others_need_resources", "higher_overburdens",
                           "smoothness_drop, needed by physics, particles"}) {
    EXPECT_NE(r.err.find(fact), std::string::npos) << fact << "\n" << r.err;
  }
  EXPECT_NE(r.err.find("tried --facts, the scene and the models"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

// The fact database: the scene's facts from its spec, the load facts predicted from the
// models with the selection in place; every fact named with its source.
TEST(SelectCli, EverySubsystemDecidesWithoutHandTypedFacts) {
  const Result r = run("select --json --scene " + kData + "/scenes/every_subsystem.json --models " + kData +
                       "/models/84017e46351272e3.json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["selections"].size(), 7u) << r.out;
  for (const auto& s : doc["selections"]) {
    EXPECT_EQ(s["source"], "selector") << s.dump();
    ASSERT_TRUE(s["facts"].is_object()) << s.dump();
    for (const auto& [name, f] : s["facts"].items()) {
      const std::string source = f["source"];
      const bool load = name.find("load") != std::string::npos || name == "cpu_can_help" ||
                        name == "others_need_resources" || name == "higher_overburdens" ||
                        name == "smoothness_drop";
      EXPECT_EQ(source, load ? "models" : "scene") << s["subsystem"] << " " << name;
      // The predicted ones name the file; the derived ones (cpu_can_help, ...) their rule.
      if (name == "gpu_load" || name == "cpu_load" || name == "higher_overburdens" || name == "smoothness_drop") {
        EXPECT_NE(f["detail"].get<std::string>().find("84017e46351272e3.json"), std::string::npos) << f.dump();
      }
    }
  }
  EXPECT_GE(doc["evaluations"].get<int>(), 1);
  EXPECT_GT(doc["predicted_frame_ms"].get<double>(), 0.0);
  // A given fact wins over the models, and says so.
  const Result given = run("select --json --scene " + kData + "/scenes/every_subsystem.json --facts gpu_load=0.3");
  ASSERT_EQ(given.status, 0) << given.err;
  const auto given_doc = nlohmann::json::parse(given.out);  // kept alive for the loop
  for (const auto& s : given_doc["selections"]) {
    if (s["facts"].contains("gpu_load")) {
      EXPECT_EQ(s["facts"]["gpu_load"]["source"], "given");
      EXPECT_EQ(s["facts"]["gpu_load"]["value"], 0.3);
    }
  }
  // --explain names each fact's value and source.
  const Result explained = run("select --explain --scene " + kData + "/scenes/every_subsystem.json");
  ASSERT_EQ(explained.status, 0) << explained.err;
  EXPECT_NE(explained.out.find("gpu_load = "), std::string::npos) << explained.out;
  EXPECT_NE(explained.out.find("(models: "), std::string::npos) << explained.out;
  EXPECT_NE(explained.out.find("caster_distance = 15  (scene)"), std::string::npos) << explained.out;
}

// --measure: the load facts from frames rendered with each selection in place.
TEST(SelectCli, MeasureReadsTheLoadsFromRenderedFrames) {
  const std::string scene = ::testing::TempDir() + "/frameplan_select_measure.json";
  std::ofstream(scene) << R"({"resolution": [96, 54], "mesh": "car", "objects": 1,
      "lights": {"static": 0, "dynamic": 1}, "caster_distance": 20, "budget_fps": 60,
      "effects": {"shading": "auto", "post": "auto"}})";
  const Result r = run("select --json --measure --scene " + scene);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["measured"], true);
  EXPECT_TRUE(doc["models"].is_null());
  ASSERT_EQ(doc["selections"].size(), 2u);
  for (const auto& s : doc["selections"]) {
    ASSERT_TRUE(s["facts"].contains("gpu_load")) << s.dump();
    EXPECT_EQ(s["facts"]["gpu_load"]["source"], "measured") << s.dump();
    EXPECT_NE(s["facts"]["gpu_load"]["detail"].get<std::string>().find("measured for the frame with"), std::string::npos);
    EXPECT_GT(s["facts"]["gpu_load"]["value"].get<double>(), 0.0);
  }
  EXPECT_GT(doc["predicted_frame_ms"].get<double>(), 0.0);
  EXPECT_EQ(run("select --measure --no-models --scene " + scene).status, 2);  // one source or the other
}

TEST(SelectCli, AFactNoKnowledgeBaseReadsIsAnError) {
  const Result r = run("select --scene " + kData + "/scenes/every_subsystem.json --facts gpu_lod=3");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("\"gpu_lod\" is no fact"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("known: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("gpu_load"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(SelectCli, MalformedFactsExitTwo) {
  const Result r =
      run("select --scene " + kData + "/scenes/reference_room.json --facts gpu_load=fast");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("gpu_load"), std::string::npos) << r.err;
}

TEST(SelectCli, ExplainShowsRulesAndMargin) {
  const Result r = run("select --explain --scene " + kData + "/scenes/reference_room.json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("RULE 2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("margin"), std::string::npos) << r.out;
}

TEST(SelectCli, EverySubsystemWithLoadFacts) {
  const Result r = run("select --json --scene " + kData +
                       "/scenes/every_subsystem.json --facts gpu_load=0.6,cpu_load=0.5,"
                       "cpu_can_help=1,others_need_resources=0,higher_overburdens=0,"
                       "smoothness_drop=0");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["selections"].size(), 7u);
  // 25 objects, nothing overburdened: T4.9 Very High physics, on the default device.
  EXPECT_EQ(doc["selections"][4]["variant"], "cpu.very_high");
}

// frameplan fuzzy eval / export: the FLD table layout of docs/design.md.
class FuzzyCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("frameplan_fuzzycli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const auto p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  std::filesystem::path dir_;
};

TEST_F(FuzzyCli, EvalPrintsInputsThenOutputsWithNineDecimals) {
  const std::string table = write("cases.fld",
                                  "light_nature dynamic_lights caster_distance\n"
                                  "1 10 80\n"
                                  "0 0 20\n");
  const Result r = run("fuzzy eval " + kData + "/knowledge/shadows.fcl --inputs " + table);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out,
            "light_nature dynamic_lights caster_distance shadows\n"
            "1.000000000 10.000000000 80.000000000 0.000000000\n"
            "0.000000000 0.000000000 20.000000000 2.000000000\n");
}

TEST_F(FuzzyCli, NoRuleFiredPrintsNan) {
  // Shading gap: GPU half used, 8 lights, nothing would overburden (data/knowledge/README.md).
  const std::string table = write("gap.fld",
                                  "gpu_load others_need_resources lights caster_distance "
                                  "higher_overburdens\n0.5 0 8 10 0\n");
  const Result r = run("fuzzy eval " + kData + "/knowledge/shading.fcl --inputs " + table);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find(" nan\n"), std::string::npos) << r.out;
}

TEST_F(FuzzyCli, ExportedFclEvaluatesTheSame) {
  const Result exported = run("fuzzy export " + kData + "/knowledge/post.fcl --to fcl");
  ASSERT_EQ(exported.status, 0) << exported.err;
  const std::string copy = write("post.fcl", exported.out);
  const std::string table = write("post.fld",
                                  "gpu_load others_need_resources higher_overburdens lights\n"
                                  "0.5 0 0 5\n1.0 0 1 15\n1.8 1 1 25\n0.9 0 0.4 12\n");
  const Result a = run("fuzzy eval " + kData + "/knowledge/post.fcl --inputs " + table);
  const Result b = run("fuzzy eval " + copy + " --inputs " + table);
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
}

// A knowledge base whose second block reads the first block's output: fuzzylite's reading
// by default, the crisp one on request (flag, or the FCL line export writes).
TEST_F(FuzzyCli, ChainingIsFuzzylitesUnlessAskedForCrisp) {
  const std::string fcl = write("chain.fcl", R"(FUNCTION_BLOCK c
VAR_INPUT x : REAL; END_VAR
VAR_OUTPUT a : REAL; b : REAL; END_VAR
FUZZIFY x RANGE := (0 .. 1); TERM hi := Ramp 0 1; END_FUZZIFY
DEFUZZIFY a RANGE := (0 .. 1); TERM lo := Triangle 0 0 1; TERM hi := Triangle 0 1 1; METHOD : COG; DEFAULT := 0; END_DEFUZZIFY
DEFUZZIFY b RANGE := (0 .. 1); TERM lo := Triangle 0 0 1; TERM hi := Triangle 0 1 1; METHOD : COG; DEFAULT := 0; END_DEFUZZIFY
RULEBLOCK first RULE 1 : IF x IS hi THEN a IS hi; RULE 2 : IF x IS NOT hi THEN a IS lo; END_RULEBLOCK
RULEBLOCK second RULE 1 : IF a IS hi THEN b IS hi; END_RULEBLOCK
END_FUNCTION_BLOCK
)");
  const std::string table = write("chain.fld", "x\n0.6\n");
  const Result activation = run("fuzzy eval " + fcl + " --inputs " + table);
  const Result crisp = run("fuzzy eval " + fcl + " --inputs " + table + " --chaining crisp");
  ASSERT_EQ(activation.status, 0) << activation.err;
  ASSERT_EQ(crisp.status, 0) << crisp.err;
  EXPECT_NE(activation.out, crisp.out);
  const Result exported = run("fuzzy export " + fcl + " --chaining crisp");
  ASSERT_EQ(exported.status, 0) << exported.err;
  EXPECT_NE(exported.out.find("// frameplan: chaining crisp"), std::string::npos) << exported.out;
  const Result again = run("fuzzy eval " + write("crisp.fcl", exported.out) + " --inputs " + table);
  EXPECT_EQ(again.out, crisp.out);
  EXPECT_EQ(run("fuzzy eval " + fcl + " --inputs " + table + " --chaining fuzzy").status, 2);
}

// fuzzylite's FLL and MATLAB's FIS: exported, read back by eval and select, evaluated the
// same; what FIS cannot say is an error naming it.
TEST_F(FuzzyCli, FllAndFisLoadAsFclDoes) {
  const std::string table = write("s.fld", "light_nature dynamic_lights caster_distance\n1 10 80\n0 0 20\n1 3 12\n");
  const Result fcl = run("fuzzy eval " + kData + "/knowledge/shadows.fcl --inputs " + table);
  ASSERT_EQ(fcl.status, 0) << fcl.err;
  const Result fll = run("fuzzy export " + kData + "/knowledge/shadows.fcl --to fll");
  ASSERT_EQ(fll.status, 0) << fll.err;
  EXPECT_NE(fll.out.find("RuleBlock: "), std::string::npos) << fll.out;
  const std::string fll_file = write("shadows.fll", fll.out);
  EXPECT_EQ(run("fuzzy eval " + fll_file + " --inputs " + table).out, fcl.out);
  EXPECT_EQ(run("fuzzy export " + fll_file + " --to fll").out, fll.out);  // round trip
  const Result fis = run("fuzzy export " + kData + "/knowledge/shadows.fcl --to fis");
  EXPECT_EQ(fis.status, 2);
  EXPECT_NE(fis.err.find("FIS cannot say a Discrete term (stationary)"), std::string::npos) << fis.err;
  // select --kb reads <subsystem>.fll as it reads .fcl.
  const std::filesystem::path kb = dir_ / "kb";
  std::filesystem::create_directories(kb);
  std::filesystem::copy_file(fll_file, kb / "shadows.fll");
  const Result a = run("select --json --scene " + kData + "/scenes/reference_room.json");
  const Result b = run("select --json --scene " + kData + "/scenes/reference_room.json --kb " + kb.string());
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(nlohmann::json::parse(a.out)["selections"][0]["variant"],
            nlohmann::json::parse(b.out)["selections"][0]["variant"]);
  EXPECT_EQ(run("fuzzy eval " + write("k.txt", "x") + " --inputs " + table).status, 2);
}

TEST_F(FuzzyCli, BadFclExitsTwoWithFileLineAndColumn) {
  const std::string fcl = write("bad.fcl",
                                "FUNCTION_BLOCK f\nVAR_INPUT\n  x : REAL;\nEND_VAR\n"
                                "FUZZIFY x\n  RANGE := (0 .. 1);\n  TERM a := (0, 0) (1, 1;\n"
                                "END_FUZZIFY\nEND_FUNCTION_BLOCK\n");
  const Result r = run("fuzzy eval " + fcl + " --inputs /dev/null");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(fcl + ":7:"), std::string::npos) << r.err;
}

TEST_F(FuzzyCli, BadTableLineExitsTwoNamingTheLine) {
  const std::string table =
      write("bad.fld", "light_nature dynamic_lights caster_distance\n1 10 80\n1 ten 80\n");
  const Result r = run("fuzzy eval " + kData + "/knowledge/shadows.fcl --inputs " + table);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(table), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(table + ":3:"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << "half-written output: " << r.out;
}

// frameplan accuracy: what accuracy costs in time, per variant.
TEST(AccuracyCli, ShadowsAgainstTheRayCastReference) {
  const Result r = run("accuracy --json --scene " + kData +
                       "/scenes/reference_room.json --resolution 160x90 --variants "
                       "depth_fail,shadow_map");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_TRUE(doc.contains("algorithms")) << r.out;
  ASSERT_EQ(doc["algorithms"].size(), 2u) << r.out;
  for (const auto& v : doc["algorithms"]) {
    // The shadow algorithms' bounds: depth_fail within 0.5% of pixels; shadow_map pinned at 2% (render tests).
    EXPECT_LT(v["mismatch_share"].get<double>(), 0.02) << v.dump();
    EXPECT_GT(v["frame_ms"].get<double>(), 0) << v.dump();
  }
}

// The shadow itself, per light: recall, precision and IoU over the counted pixels, with
// the image-wide share kept beside them; --diff-png writes one image per algorithm and light.
TEST(AccuracyCli, ShadowRecallPrecisionIouAndDiffImages) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("frameplan_cli_diff_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const Result r = run("accuracy --json --frames 0 --scene " + kData +
                       "/scenes/reference_room.json --resolution 160x90 --variants "
                       "depth_fail,mccool --diff-png " + dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["algorithms"].size(), 2u) << r.out;
  const int lights = doc["algorithms"][0]["lights"].size();
  ASSERT_GE(lights, 1);
  for (const auto& v : doc["algorithms"]) {
    const auto& s = v["shadow"];
    for (const char* key : {"recall", "precision", "iou"}) {
      EXPECT_GE(s[key].get<double>(), 0.0) << v.dump();
      EXPECT_LE(s[key].get<double>(), 1.0) << v.dump();
    }
    // The confusion adds up, and the IoU is what its counts give.
    const double tp = s["true_shadowed"], fl = s["false_lit"], fs = s["false_shadowed"];
    EXPECT_EQ(s["reference_shadowed"].get<double>(), tp + fl) << v.dump();
    if (tp + fl + fs > 0) {
      EXPECT_NEAR(s["iou"].get<double>(), tp / (tp + fl + fs), 1e-12);
    }
    EXPECT_TRUE(v["lights"][0].contains("image")) << v.dump();
  }
  // depth_fail is exact to within its shadow's edge pixels (render tests pin it).
  EXPECT_GT(doc["algorithms"][0]["shadow"]["iou"].get<double>(), 0.9) << r.out;
  ASSERT_EQ(doc["diff_png"].size(), 2u * lights) << r.out;
  for (const auto& path : doc["diff_png"]) {
    EXPECT_TRUE(std::filesystem::is_regular_file(path.get<std::string>())) << path;
  }
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "mccool_light0.png"));
  std::filesystem::remove_all(dir);
}

// What accuracy costs in time per parameter: a map-based algorithm once per map size in
// its range (the rest named on stderr), the others once.
TEST(AccuracyCli, MapSizesMeasureEachMapBasedAlgorithmPerSize) {
  const Result r = run("accuracy --json --frames 1 --scene " + kData +
                       "/scenes/reference_room.json --resolution 96x54 --variants "
                       "depth_fail,shadow_map,mccool --map-sizes 64,1024");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  std::vector<std::string> got;
  for (const auto& v : doc["algorithms"]) {
    got.push_back(v["variant"].get<std::string>() + "@" + std::to_string(v["map_size"].get<int>()));
  }
  EXPECT_EQ(got, (std::vector<std::string>{"shadows.depth_fail@0", "shadows.shadow_map@64",
                                           "shadows.shadow_map@1024", "shadows.mccool@64"}))
      << r.out;
  ASSERT_EQ(doc["skipped"].size(), 1u) << r.out;
  EXPECT_NE(r.err.find("mccool at 1024"), std::string::npos) << r.err;
}

// A spec's shadow_map_size sizes the map-based algorithms (one --map-sizes size; the flag
// replaces it) and leaves the others as they are; `run` refuses it for an algorithm with
// no map, naming the key.
TEST(AccuracyCli, TheSpecsMapSizeSizesTheMapBasedAlgorithms) {
  const std::string spec = ::testing::TempDir() + "/frameplan_sized_spec.json";
  std::ofstream(spec) << R"({"resolution": [96, 54], "mesh": "car", "lights": {"static": 0, "dynamic": 1},
      "shadow_map_size": 64, "effects": {"shadows": "depth_fail"}})";
  const Result r = run("accuracy --json --frames 0 --scene " + spec + " --variants depth_fail,shadow_map");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["algorithms"].size(), 2u) << r.out;
  EXPECT_EQ(doc["algorithms"][0]["map_size"], 0) << r.out;
  EXPECT_EQ(doc["algorithms"][1]["map_size"], 64) << r.out;
  const Result flag = run("accuracy --json --frames 0 --scene " + spec + " --variants shadow_map --map-sizes 128");
  ASSERT_EQ(flag.status, 0) << flag.err;
  EXPECT_EQ(nlohmann::json::parse(flag.out)["algorithms"][0]["map_size"], 128) << flag.out;
  const Result refused = run("run --frames 1 --scene " + spec);
  EXPECT_EQ(refused.status, 2) << refused.err;
  EXPECT_NE(refused.err.find("shadow_map_size: depth_fail has no map"), std::string::npos) << refused.err;
}

TEST(AccuracyCli, DiffPngOnlyForShadows) {
  const Result r = run("accuracy --subsystem physics --diff-png /tmp/x");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--diff-png is for --subsystem shadows"), std::string::npos) << r.err;
  const Result sizes = run("accuracy --subsystem particles --map-sizes 64");
  EXPECT_EQ(sizes.status, 2);
  EXPECT_NE(sizes.err.find("--map-sizes is for --subsystem shadows"), std::string::npos) << sizes.err;
}

TEST(AccuracyCli, PhysicsLevelsTradeErrorForTime) {
  const Result r = run("accuracy --json --subsystem physics");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto levels = nlohmann::json::parse(r.out)["levels"];
  ASSERT_EQ(levels.size(), 4u);
  // off is the least accurate, very_high the most (sim/accuracy.h).
  EXPECT_GT(levels[0]["error"].get<double>(), levels[3]["error"].get<double>());
}

// Both physics scenes, CPU and GPU, every row naming its scene; box rows add the RMS angle.
TEST(AccuracyCli, PhysicsRowsForTheSphereAndTheBoxRoom) {
  const Result r = run("accuracy --json --subsystem physics");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  for (const char* key : {"levels", "gpu_levels", "box_levels", "gpu_box_levels"}) {
    ASSERT_EQ(doc[key].size(), 4u) << key;
    const bool boxes = std::string(key).find("box") != std::string::npos;
    for (const auto& row : doc[key]) {
      EXPECT_EQ(row["scene"], boxes ? "box_room" : "sphere_room") << row.dump();
      EXPECT_EQ(row.contains("orientation_error_rad"), boxes) << row.dump();
      EXPECT_GE(row["error"].get<double>(), 0.0) << row.dump();
    }
  }
  EXPECT_LT(doc["box_levels"][3]["error"].get<double>(), doc["box_levels"][1]["error"].get<double>());
  ASSERT_EQ(doc["scenes"].size(), 2u);
  EXPECT_EQ(doc["scenes"][1]["boxes"], 63);
  const Result text = run("accuracy --subsystem physics");
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_NE(text.out.find("scene box_room: 125 bodies (63 boxes)"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("orientation (rad)"), std::string::npos) << text.out;
}

TEST(AccuracyCli, ThakurIsBuiltAndMeasured) {
  const Result r = run("accuracy --json --scene " + kData +
                       "/scenes/reference_room.json --resolution 96x54 --variants thakur");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["algorithms"].size(), 1u) << r.out;
  const auto& v = doc["algorithms"][0];
  // thakur: within its pinned 0.5% (tests/render/shadows_accuracy_test.cpp); measured 0.02%.
  EXPECT_LT(v["mismatch_share"].get<double>(), 0.005) << v.dump();
  EXPECT_GT(v["frame_ms"].get<double>(), 0) << v.dump();
}

// A map size the algorithm cannot take: exit 2, the value's place in the sweep file
// named, no database written.
TEST_F(DbCli, BenchRefusesAMapSizeItsAlgorithmCannotTake) {
  std::ofstream(p("sized.json")) << R"({"name": "sized", "axes": {"variant": ["shadows.thakur"],
      "lights": [1], "mesh": ["car"], "resolution": [[64, 36]], "shadow_map_size": [256, 4096]}})";
  const Result r = run("bench --sweep " + p("sized.json") + " --db " + p("sized.sqlite"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("axes.shadow_map_size[1]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("thakur_table_size must be 16 to 1024"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(p("sized.sqlite")));
}

// The report's C4 reads a dataset's map-size series (data/perf/<machine>/shadow_map_size.csv
// beside its reference.csv): measured frame times by map size with their IoU.
TEST(ReportCli, C4ReadsTheShippedMapSizeSeries) {
  const std::string out = ::testing::TempDir() + "/frameplan_report_series";
  std::filesystem::remove_all(out);
  const Result r =
      run("report --models " + kData + "/models/6aec72d885c7b916.json --no-accuracy --no-transfer --out " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(out + "/report.md");
  const std::string md((std::istreambuf_iterator<char>(in)), {});
  const std::size_t c4 = md.find("| C4 |");
  ASSERT_NE(c4, std::string::npos);
  const std::string row = md.substr(c4, md.find('\n', c4) - c4);
  EXPECT_NE(row.find("shadow_map by map size: 32^2"), std::string::npos) << row;
  EXPECT_NE(row.find("4096^2"), std::string::npos) << row;
  EXPECT_NE(row.find("(IoU 0.9"), std::string::npos) << row;
  EXPECT_NE(md.find("shadow_map_size.csv (car, 640x360, 1 dynamic light)"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(out + "/figures/accuracy_shadows_map_size.svg"));
  EXPECT_EQ(md.find("## Moving the models to another machine"), std::string::npos);  // --no-transfer
  std::filesystem::remove_all(out);
}

// The calibration's transfer between the two shipped datasets, both ways, charted (the
// evaluation runs in the report's process: release build only, where it takes seconds).
TEST(ReportCli, ChartsTheTransferBetweenTheShippedMachines) {
  SKIP_UNDER_SANITIZERS();
  const std::string out = ::testing::TempDir() + "/frameplan_report_transfer";
  std::filesystem::remove_all(out);
  const Result r = run("report --models " + kData + "/models/6aec72d885c7b916.json --no-accuracy --out " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(out + "/report.md");
  const std::string md((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(md.find("## Moving the models to another machine"), std::string::npos);
  EXPECT_NE(md.find("| 40 | "), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(out + "/figures/fig_calibration_transfer_1.svg"));
  EXPECT_TRUE(std::filesystem::exists(out + "/figures/fig_calibration_transfer_2.svg"));
  std::filesystem::remove_all(out);
}

// --measure writes its own database: a CSV alongside it, or no time to spend, is a usage
// error before anything is measured.
TEST(ReportCli, MeasureRefusesACsvAndAZeroBudget) {
  const std::string out = ::testing::TempDir() + "/frameplan_report_measure";
  const Result csv = run("report --measure --no-accuracy --perf " + kData +
                         "/perf/6aec72d885c7b916/reference.csv --out " + out);
  EXPECT_EQ(csv.status, 2);
  EXPECT_NE(csv.err.find("--measure and --perf"), std::string::npos) << csv.err;
  const Result zero = run("report --measure --no-accuracy --minutes 0 --out " + out);
  EXPECT_EQ(zero.status, 2);
  EXPECT_NE(zero.err.find("--minutes"), std::string::npos) << zero.err;
  EXPECT_FALSE(std::filesystem::exists(out + ".sqlite"));
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(DbCli, BenchRecordsTheCoreSplit) {
  const std::string sweep = tiny_sweep("split");
  // 1 rasterizer thread, and 0: llvmpipe rasterizes in the calling thread (the reference
  // dataset's set-up).
  for (const std::string threads : {"1", "0"}) {
    const auto [header, row] =
        bench_first_row(sweep, "s" + threads, " --lp-threads " + threads + " --pin 0 --json");
    // lp_num_threads and core_pinning columns: ...,<threads>,0,<run key>...
    EXPECT_NE(row.find("," + threads + ",0,"), std::string::npos) << row;
  }
  EXPECT_EQ(run("bench --sweep " + sweep + " --db " + p("t.sqlite") + " --pin x").status, 2);
  // --pin-fastest pins the one drawing thread: refused unless llvmpipe draws in it.
  const Result unpinned = run("bench --sweep " + sweep + " --db " + p("f.sqlite") + " --pin-fastest");
  EXPECT_EQ(unpinned.status, 2);
  EXPECT_NE(unpinned.err.find("--lp-threads 0"), std::string::npos) << unpinned.err;
  EXPECT_FALSE(std::filesystem::exists(p("f.sqlite")));
  // With it, each row records the CPUs' probes, the one chosen and where its frames ran.
  ASSERT_EQ(run("bench --sweep " + sweep + " --db " + p("f.sqlite") +
                " --lp-threads 0 --pin-fastest").status, 0);
  ASSERT_EQ(run("db export " + p("f.sqlite") + " --csv " + p("f.csv")).status, 0);
  std::ifstream csv(p("f.csv"));
  const std::string text((std::istreambuf_iterator<char>(csv)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"\"cpus\"\":{\"\"frames\"\":{"), std::string::npos) << text.substr(0, 2000);
  EXPECT_NE(text.find(",host_probe_ms,"), std::string::npos);
  EXPECT_EQ(run("bench --sweep " + sweep + " --db " + p("t.sqlite") + " --lp-threads -1").status,
            2);
}

// bench and run keep the heap resident unless told `--heap trim` (measure/heap.h), the
// rows say which (the CSV's last column), and validate renders its real runs the way its
// models' rows were measured.
TEST_F(DbCli, BenchAndRunRecordTheHeapPolicy) {
  const std::string sweep = tiny_sweep("heap");
  for (const std::string heap : {"", "resident", "trim"}) {
    const auto [header, row] =
        bench_first_row(sweep, "h" + heap, (heap.empty() ? "" : " --heap " + heap) + " --json");
    EXPECT_EQ(header.substr(header.rfind(',')), ",heap") << header;
    // An AddressSanitizer build has no glibc heap to keep (measure/heap.h): its rows say "".
    const bool kept = heap != "trim" && frameplan::measure::kHeapCanBeKept;
    EXPECT_EQ(row.substr(row.rfind(',')), kept ? ",resident" : ",") << row;
  }
  EXPECT_EQ(run("bench --sweep " + sweep + " --db " + p("x.sqlite") + " --heap huge").status, 2);

  // A small scene with its variants named (run renders it; `auto` would start the live engine).
  const std::string scene = p("small.json");
  std::ofstream(scene) << R"({"resolution": [160, 90], "mesh": "car", "objects": 1,
    "lights": {"static": 0, "dynamic": 1}, "effects": {"shadows": "shadow_map"}})";
  for (const std::string heap : {"resident", "trim"}) {
    const Result r = run("run --frames 2 --warmup 0 --json --heap " + heap + " --scene " + scene);
    ASSERT_EQ(r.status, 0) << r.err;
    const bool kept = heap == "resident" && frameplan::measure::kHeapCanBeKept;
    EXPECT_EQ(nlohmann::json::parse(r.out)["heap"], kept ? "resident" : "") << r.out;
  }

  std::ifstream shipped(kData + "/models/default.json");
  nlohmann::json models = nlohmann::json::parse(shipped);
  models["heap"] = "resident";
  std::ofstream(p("models.json")) << models.dump();
  std::filesystem::create_directories(p("scenarios"));
  std::filesystem::copy_file(kData + "/scenarios/X-LI.json", p("scenarios/X-LI.json"));
  const Result v = run("validate --mode both --resolution 64x36 --json --scenarios " +
                       p("scenarios") + " --models " + p("models.json"));
  // Whether the real runs' verdicts hold depends on the frames this host draws (a loaded
  // host can turn one: exit 1); the heap they ran with does not.
  ASSERT_TRUE(v.status == 0 || v.status == 1) << v.status << ": " << v.err;
  EXPECT_EQ(v.err.find("real runs: the heap kept resident, as the models' rows were measured") !=
                std::string::npos,
            frameplan::measure::kHeapCanBeKept)
      << v.err;
}

TEST_F(DbCli, ValidateRendersWithTheModelsLlvmpipeThreads) {
  // Real runs beside models run the way the models' rows were measured.
  std::ifstream shipped(kData + "/models/default.json");
  nlohmann::json models = nlohmann::json::parse(shipped);
  models["lp_num_threads"] = "0";
  std::ofstream(p("models.json")) << models.dump();
  std::filesystem::create_directories(p("scenarios"));
  std::filesystem::copy_file(kData + "/scenarios/X-LI.json", p("scenarios/X-LI.json"));
  const std::string args = "validate --mode both --resolution 64x36 --json --scenarios " +
                           p("scenarios") + " --models " + p("models.json");
  const Result set = run(args, "env -u LP_NUM_THREADS");
  ASSERT_EQ(set.status, 0) << set.err;
  EXPECT_NE(set.err.find("real runs: LP_NUM_THREADS=0, as the models' rows were measured"),
            std::string::npos)
      << set.err;
  const Result other = run(args, "LP_NUM_THREADS=1");
  ASSERT_EQ(other.status, 0) << other.err;
  EXPECT_NE(other.err.find("LP_NUM_THREADS=1 here, the models' rows were measured with "
                           "LP_NUM_THREADS=0"),
            std::string::npos)
      << other.err;
}

// A mesh whose index order makes llvmpipe shade its vertices again and again
// (scene/mesh_properties.h) is predicted as if it did not, and predict and plan say so; the
// same sphere in strip order is not named.
TEST_F(DbCli, PredictAndPlanNameAMeshShadedOverAndOver) {
  const int nu = 96, nv = 50;
  std::string vertices, strip, scattered;
  for (int j = 0; j <= nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const double th = 3.14159265358979 * j / nv, ph = 2 * 3.14159265358979 * i / nu;
      vertices += "v " + std::to_string(std::sin(th) * std::cos(ph)) + " " +
                  std::to_string(std::cos(th)) + " " + std::to_string(std::sin(th) * std::sin(ph)) +
                  "\n";
    }
  }
  std::vector<std::string> faces;
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const int a = j * nu + i + 1, b = j * nu + (i + 1) % nu + 1, c = a + nu, d = b + nu;
      faces.push_back("f " + std::to_string(a) + " " + std::to_string(c) + " " + std::to_string(b) + "\n");
      faces.push_back("f " + std::to_string(b) + " " + std::to_string(c) + " " + std::to_string(d) + "\n");
    }
  }
  for (const std::string& f : faces) strip += f;
  for (std::size_t k = 0; k < 37; ++k) {
    for (std::size_t t = k; t < faces.size(); t += 37) scattered += faces[t];
  }
  std::ofstream(p("strip.obj")) << vertices << strip;
  std::ofstream(p("scattered.obj")) << vertices << scattered;
  for (const std::string mesh : {"strip", "scattered"}) {
    std::ofstream(p(mesh + ".json")) << R"({"mesh": ")" + p(mesh + ".obj") +
                                            R"(", "lights": {"dynamic": 8}, "resolution": [320, 180],
      "effects": {"shadows": "shadow_map"}})";
    for (const std::string command : {"predict", "plan --target-fps 30"}) {
      const Result r = run(command + " --scene " + p(mesh + ".json"));
      ASSERT_EQ(r.status, 0) << r.err;
      const std::size_t note = r.err.find("note: " + p(mesh + ".obj") + ": its index order");
      EXPECT_EQ(note != std::string::npos, mesh == "scattered") << command << "\n" << r.err;
    }
  }
}

// Models fitted on another CPU: predict and plan still answer (their times), and say on
// stderr whose times they are; a models file that does not record its CPU says nothing.
TEST_F(DbCli, PredictSaysWhenTheModelsAreAnotherCpusTimes) {
  std::ifstream shipped(kData + "/models/default.json");
  nlohmann::json models = nlohmann::json::parse(shipped);
  models["cpu_model"] = "Imaginary CPU 9000";
  std::ofstream(p("other.json")) << models.dump();
  const std::string scene = " --scene " + kData + "/scenes/reference_room.json";
  const Result r = run("predict --models " + p("other.json") + scene);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("frame "), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("note: the models (machine 84017e46351272e3) were fitted on CPU "
                       "\"Imaginary CPU 9000\""),
            std::string::npos)
      << r.err;
  const Result plan = run("plan --target-fps 30 --models " + p("other.json") + scene);
  ASSERT_EQ(plan.status, 0) << plan.err;
  EXPECT_NE(plan.err.find("Imaginary CPU 9000"), std::string::npos) << plan.err;
  // A shipped models file fitted on this machine's CPU (another machine key) is named.
  std::string cpu;
  {
    std::ifstream info("/proc/cpuinfo");
    for (std::string line; std::getline(info, line);) {
      if (line.rfind("model name", 0) == 0) {
        cpu = line.substr(line.find(':') + 2);
        break;
      }
    }
  }
  std::string expected;
  for (const char* key : {"6aec72d885c7b916"}) {
    std::ifstream f(kData + "/models/" + key + ".json");
    if (nlohmann::json::parse(f).value("cpu_model", "") == cpu) expected = key;
  }
  const std::size_t named = r.err.find("was fitted on this CPU (--models ");
  if (expected.empty()) {
    EXPECT_EQ(named, std::string::npos) << r.err;
  } else {
    EXPECT_NE(r.err.find("/models/" + expected + ".json was fitted on this CPU"),
              std::string::npos)
        << r.err;
  }
  models.erase("cpu_model");
  models.erase("cores");
  std::ofstream(p("unknown.json")) << models.dump();
  const Result quiet = run("predict --models " + p("unknown.json") + scene);
  ASSERT_EQ(quiet.status, 0) << quiet.err;
  EXPECT_EQ(quiet.err.find("note:"), std::string::npos) << quiet.err;
}

// Physics and particle variants in a sweep are measured by stepping the real simulation
// (measure/sim_harness.h), CPU or GPU (compute shaders): per step a time and its work.
TEST_F(DbCli, BenchMeasuresSimulationVariantsByStepping) {
  std::ofstream(p("sim.json")) << R"({"name": "sim", "base": {"budget_fps": 60},
    "axes": {"variant": ["physics.cpu.low", "physics.cpu.very_high", "physics.gpu.high"],
             "objects": [25, 200]},
    "repetition": {"warmup_frames": 2, "min_frames": 8, "max_frames": 8}})";
  const Result r = run("bench --sweep " + p("sim.json") + " --db " + p("sim.sqlite"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("6 measured"), std::string::npos) << r.out;
  ASSERT_EQ(run("db export " + p("sim.sqlite") + " --csv " + p("sim.csv")).status, 0);
  std::ifstream in(p("sim.csv"));
  std::string line;
  std::getline(in, line);
  int cpu = 0, gpu = 0;
  while (std::getline(in, line)) {
    if (line.find(",frame_ms,") == std::string::npos) continue;  // also cpu_utilisation, work
    cpu += line.find("physics.cpu.") != std::string::npos ? 1 : 0;
    gpu += line.find("physics.gpu.") != std::string::npos ? 1 : 0;
    EXPECT_NE(line.find("\"\"harness\"\":\"\"simulation\"\""), std::string::npos) << line;
  }
  EXPECT_EQ(cpu, 4);
  EXPECT_EQ(gpu, 2);

  std::ofstream(p("particles.json")) << R"({"name": "pa", "base": {"budget_fps": 30},
    "axes": {"variant": ["particles.cpu.low", "particles.gpu.very_high"], "particles": [4000]},
    "repetition": {"warmup_frames": 1, "min_frames": 6, "max_frames": 6}})";
  const Result pa = run("bench --sweep " + p("particles.json") + " --db " + p("pa.sqlite") + " --json");
  ASSERT_EQ(pa.status, 0) << pa.err;
  EXPECT_EQ(nlohmann::json::parse(pa.out)["measured"].get<int>(), 2) << pa.out;
}

// Quality groupings: what accuracy costs in time, PSNR/SSIM against the highest
// grouping of the subsystem; the reference itself is exact (null PSNR in JSON, SSIM 1).
TEST(AccuracyCli, GroupingsAgainstTheHighestOfTheirSubsystem) {
  const Result r = run("accuracy --json --subsystem post --scene " + kData +
                       "/scenes/reference_room.json --resolution 96x54 --frames 1");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["reference"], "post.high");
  ASSERT_EQ(doc["groupings"].size(), 3u) << r.out;
  for (const auto& g : doc["groupings"]) {
    EXPECT_GT(g["frame_ms"].get<double>(), 0) << g.dump();
    if (g["variant"] == "post.high") {
      EXPECT_TRUE(g["psnr_db"].is_null()) << g.dump();
      EXPECT_DOUBLE_EQ(g["ssim"].get<double>(), 1.0);
    } else {
      // A lower grouping differs from the reference, but is the same scene: SSIM in (0, 1).
      EXPECT_GT(g["ssim"].get<double>(), 0.0) << g.dump();
      EXPECT_LT(g["ssim"].get<double>(), 1.0) << g.dump();
      EXPECT_GT(g["psnr_db"].get<double>(), 10.0) << g.dump();
    }
  }
  EXPECT_EQ(run("accuracy --subsystem post").status, 2);  // needs --scene
}

// Simulate only the effects a scene calls for, seen from the CLI: a post grouping
// allocates post targets and no cube map; the same scene without it allocates neither.
TEST(RunCli, GroupingsBuildOnlyWhatTheSpecNames) {
  const std::string dir = ::testing::TempDir();
  const std::string with_post = dir + "/frameplan_with_post.json";
  const std::string plain = dir + "/frameplan_plain.json";
  const std::string base = R"("resolution": [96, 54], "mesh": "car", "objects": 1,
      "lights": {"static": 0, "dynamic": 2}, "caster_distance": 20)";
  std::ofstream(with_post) << "{" << base << R"(, "effects": {"post": "high"}})";
  std::ofstream(plain) << "{" << base << "}";
  const Result a = run("run --json --frames 2 --scene " + with_post);
  ASSERT_EQ(a.status, 0) << a.err;
  const auto ga = nlohmann::json::parse(a.out)["groupings"];
  EXPECT_GT(ga["post_targets_allocated"].get<int>(), 0) << ga.dump();
  EXPECT_EQ(ga["cube_maps_allocated"].get<int>(), 0) << ga.dump();
  const Result b = run("run --json --frames 2 --scene " + plain);
  ASSERT_EQ(b.status, 0) << b.err;
  const auto gb = nlohmann::json::parse(b.out)["groupings"];
  EXPECT_EQ(gb["post_targets_allocated"].get<int>(), 0) << gb.dump();
  EXPECT_EQ(gb["cube_maps_allocated"].get<int>(), 0) << gb.dump();
  EXPECT_EQ(gb["programs"].get<int>(), 0) << gb.dump();
}

namespace {

// `frameplan tune`: a knowledge base per subsystem re-tuned to this machine, judged beside
// the thesis's on the tuning grid, a held-out grid and the replay.
class TuneCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("frameplan_tune_cli_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
  const std::string models_ = kData + "/models/6aec72d885c7b916.json";
};

// One run: the JSON, and the files, which are the shipped tuned folder today (regenerate it,
// `frameplan tune --models data/models/6aec72d885c7b916.json --out data/tuned/6aec72d885c7b916`,
// when the models or measurements change).
TEST_F(TuneCli, WritesEveryKnowledgeBaseJudgedBesideTheThesissAsShipped) {
  SKIP_UNDER_SANITIZERS();
  const Result r = run("tune --json --models " + models_ + " --out " + dir_.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["subsystems"].size(), 7u);
  int agree = 0, scenes = 0, thesis_agree = 0;
  for (const auto& s : doc["subsystems"]) {
    EXPECT_TRUE(std::filesystem::exists(s["file"].get<std::string>())) << s["file"];
    EXPECT_EQ(s["tuned"]["gaps"], 0) << s["subsystem"];
    EXPECT_EQ(s["tuned"]["monotonicity"], 0) << s["subsystem"];
    agree += s["tuned"]["held_out_grid"]["agree"].get<int>();
    thesis_agree += s["thesis"]["held_out_grid"]["agree"].get<int>();
    scenes += s["tuned"]["held_out_grid"]["scenes"].get<int>();
    EXPECT_FALSE(s["levels"].empty());
  }
  EXPECT_GE(agree, 0.95 * scenes);
  EXPECT_LT(thesis_agree, agree);
  EXPECT_EQ(doc["replay_steps"], 68);
  EXPECT_NE(doc["measurements"].get<std::string>().find("held_out.csv"), std::string::npos);
  for (const char* s : {"shadows", "shading", "illumination", "reflection", "physics", "particles", "post"}) {
    std::ifstream a(dir_ / (std::string(s) + ".fcl")), b(kData + "/tuned/6aec72d885c7b916/" + s + ".fcl");
    const std::string written((std::istreambuf_iterator<char>(a)), {}), shipped((std::istreambuf_iterator<char>(b)), {});
    EXPECT_FALSE(written.empty()) << s;
    EXPECT_EQ(written, shipped) << s;
  }
}

TEST_F(TuneCli, BadSubsystemExitsTwoAndWritesNothing) {
  const Result r = run("tune --models " + models_ + " --out " + dir_.string() + " --subsystem lighting");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--subsystem \"lighting\""), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir_));
}

TEST_F(TuneCli, BadMeasurementsExitTwoAndWriteNothing) {
  std::filesystem::create_directories(dir_.parent_path());
  const std::string bad = (dir_.parent_path() / ("frameplan_tune_bad_" + std::to_string(::getpid()) + ".csv")).string();
  std::ofstream(bad) << "not,a,performance,csv\n";
  const Result r = run("tune --models " + models_ + " --out " + dir_.string() + " --perf " + bad);
  std::filesystem::remove(bad);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(bad), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir_));
}

// validate --compare-kb: the tuned folder replayed beside the thesis's on the same frames;
// the thesis's facts cannot feed the tuned rules, so their verification does not apply.
// --mode live: one engine per scenario, every step forward and then in reverse, each judged
// by what the engine settled on; the scene changes between steps carry the selection over.
TEST(ValidateCli, LiveModeRunsEachStepForwardAndInReverse) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("frameplan_live_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "X-T.json") << R"({"id": "X-T", "subsystem": "shading",
    "base": {"resolution": [160, 90], "mesh": "car", "objects": 1, "budget_fps": 30, "effects": {"shading": "auto"}},
    "steps": [
      {"claim": "X-T step 1", "condition": "one light", "scene": {"lights": {"static": 0, "dynamic": 1}},
       "thesis_facts": {}, "expected": "very_high"},
      {"claim": "X-T step 2", "condition": "eight lights", "scene": {"lights": {"static": 0, "dynamic": 8}},
       "thesis_facts": {}, "expected": "low"}]})";
  const std::filesystem::path report = dir / "report";
  const Result r = run("validate --mode live --json --live-frames 6 --evaluate-every 2 --scenarios " + dir.string() +
                       " --kb " + kData + "/tuned/6aec72d885c7b916 --models " + kData +
                       "/models/6aec72d885c7b916.json --report " + report.string());
  ASSERT_EQ(r.status, 0) << r.err;
  // The report draws the live figure: every frame's FPS, the selection marked where it changes.
  std::ifstream md_in(report / "report.md");
  const std::string md((std::istreambuf_iterator<char>(md_in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("## The live engine (Figs 5.4-5.16)"), std::string::npos);
  EXPECT_NE(md.find("figures/fig5_live_X_T.svg"), std::string::npos);
  EXPECT_NE(md.find("| X-T | X-T step 2 | reverse |"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(report / "figures" / "fig5_live_X_T.svg"));
  std::filesystem::remove_all(dir);
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["steps"].size(), 4u);
  const std::vector<std::string> claims = {"X-T step 1", "X-T step 2", "X-T step 2", "X-T step 1"};
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& st = doc["steps"][i];
    EXPECT_EQ(st["claim"], claims[i]);
    EXPECT_EQ(st["reverse"], i >= 2);
    EXPECT_EQ(st["frames"], 6);
    EXPECT_FALSE(st["settled"].get<std::string>().empty());
    EXPECT_EQ(st["agrees"], st["settled"] == st["expected"]);
  }
  // The first step's scene is built before its first frame; the second is a new scene.
  EXPECT_GT(doc["steps"][1]["scene_change_ms"].get<double>(), 0.0);
  EXPECT_EQ(doc["judged"], 4);
  EXPECT_TRUE(doc["drift"]["before"].contains("median_ms"));
}

TEST(ValidateCli, ComparesTwoKnowledgeBaseFolders) {
  SKIP_UNDER_SANITIZERS();
  const Result r = run("validate --json --models " + kData + "/models/6aec72d885c7b916.json --kb " + kData +
                       "/tuned/6aec72d885c7b916 --compare-kb " + kData + "/knowledge");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["failed"], 0);
  EXPECT_EQ(doc["not_applicable"], doc["steps"]);
  const auto& cmp = doc["comparison"];
  ASSERT_EQ(cmp.size(), 2u);
  EXPECT_EQ(cmp[1]["label"], "thesis");
  EXPECT_GT(cmp[0]["replay_model_best_fit"].get<int>(), cmp[1]["replay_model_best_fit"].get<int>());
  EXPECT_EQ(cmp[0]["held_out_grid"].size(), 7u);
}

}  // namespace

namespace {

// Without --models, predict (like plan, select, validate, report and tune) reads the models
// file fitted on this machine's CPU: the user's models folder first, then the shipped ones;
// and says which and why.
class DefaultModelsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("frameplan_models_dir_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string env() const { return "FRAMEPLAN_MODELS_DIR=" + dir_.string(); }
  std::filesystem::path dir_;
  const std::string scene_ = " --scene " + kData + "/scenes/reference_room.json";
};

TEST_F(DefaultModelsCli, ReadsTheFileFittedOnThisMachineAndSaysWhy) {
  // This machine's CPU, as the choice names it.
  const Result first = run("predict --json" + scene_, env());
  ASSERT_EQ(first.status, 0) << first.err;
  const std::size_t open = first.err.find("CPU (\"");
  ASSERT_NE(open, std::string::npos) << first.err;
  const std::size_t close = first.err.find("\", ", open + 6);
  const std::string cpu = first.err.substr(open + 6, close - open - 6);
  const int cores = std::atoi(first.err.c_str() + close + 3);
  ASSERT_GT(cores, 0) << first.err;

  // A file in the user's folder fitted on this CPU wins over the shipped ones; one fitted on
  // another CPU is passed over.
  std::ifstream xeon(kData + "/models/84017e46351272e3.json");
  nlohmann::json mine = nlohmann::json::parse(xeon);
  mine["cpu_model"] = cpu;
  mine["cores"] = cores;
  mine["machine_key"] = "mine";
  std::ofstream(dir_ / "mine.json") << mine.dump();
  nlohmann::json foreign = mine;
  foreign["cpu_model"] = "Some Other CPU";
  foreign["machine_key"] = "foreign";
  std::ofstream(dir_ / "foreign.json") << foreign.dump();
  const Result chosen = run("predict --json" + scene_, env());
  ASSERT_EQ(chosen.status, 0) << chosen.err;
  EXPECT_NE(chosen.err.find("models: " + (dir_ / "mine.json").string() + " (fitted on this machine's CPU"),
            std::string::npos)
      << chosen.err;
  EXPECT_NE(chosen.err.find("from the user's models folder"), std::string::npos) << chosen.err;
  EXPECT_EQ(chosen.err.find("note: the models"), std::string::npos) << chosen.err;  // no CPU mismatch
  // Its numbers are that file's: the same as naming it.
  const Result named = run("predict --json --models " + (dir_ / "mine.json").string() + scene_, env());
  ASSERT_EQ(named.status, 0) << named.err;
  EXPECT_EQ(nlohmann::json::parse(chosen.out), nlohmann::json::parse(named.out));
  EXPECT_EQ(named.err.find("models: "), std::string::npos) << named.err;  // named: nothing to say
  // plan and select choose the same way.
  for (const std::string& cmd : {"plan --target-fps 30 --json" + scene_, "select --json" + scene_}) {
    const Result r = run(cmd, env());
    EXPECT_NE(r.err.find("models: " + (dir_ / "mine.json").string()), std::string::npos) << cmd << "\n" << r.err;
  }
}

}  // namespace

namespace {

// frameplan calibrate: the offline evaluation on the shipped datasets, the score of a
// models file on a dataset, and a real calibration that resumes and installs itself.
TEST(CalibrateCli, EvaluatesTheTransferBetweenTheShippedMachines) {
  SKIP_UNDER_SANITIZERS();
  const Result r = run("calibrate --json --evaluate " + kData + "/models/84017e46351272e3.json " + kData +
                       "/perf/6aec72d885c7b916/reference.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  bool forty = false;
  for (const auto& p : doc["points"]) {
    EXPECT_LT(p["method"]["median"].get<double>(), p["unchanged"]["median"].get<double>());
    if (p["k"] == 40) {
      forty = true;
      EXPECT_LE(p["method"]["median"].get<double>(), 0.06);
      EXPECT_LE(p["method"]["p95"].get<double>(), 0.20);
    }
  }
  EXPECT_TRUE(forty);
}

TEST(CalibrateCli, BadInputExitsTwo) {
  EXPECT_EQ(run("calibrate").status, 2);  // neither --out nor --evaluate
  const Result missing = run("calibrate --evaluate /nonexistent/models.json " + kData + "/perf/6aec72d885c7b916/reference.csv");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("/nonexistent/models.json"), std::string::npos) << missing.err;
  EXPECT_EQ(run("calibrate --out /tmp/x.json --minutes -1").status, 2);
}

class CalibrateRun : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("frameplan_calibrate_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_ / "models");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(CalibrateRun, MeasuresResumesAndBecomesThisMachinesDefault) {
  const std::string env = "FRAMEPLAN_MODELS_DIR=" + (dir_ / "models").string();
  const std::string args = "calibrate --json --max-configurations 3 --out " + (dir_ / "cal.json").string();
  const Result first = run(args, env);
  ASSERT_EQ(first.status, 0) << first.err;
  const auto a = nlohmann::json::parse(first.out);
  EXPECT_EQ(a["measured"], 3);
  // A row the sweep flags noisy is measured but not calibrated on.
  const int used = a["configurations"].get<int>();
  EXPECT_GE(used, 1);
  EXPECT_LE(used, 3);
  EXPECT_NE(first.err.find("[3/3]"), std::string::npos) << first.err;  // progress with the ETA
  // Run again: the measurements are kept in the database, nothing is measured twice.
  const Result again = run(args, env);
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(again.out)["resumed"], 3);
  EXPECT_EQ(nlohmann::json::parse(again.out)["measured"], 0);
  // The file records its source and its rows, and predict now reads it by default.
  std::ifstream in(dir_ / "cal.json");
  const auto models = nlohmann::json::parse(in);
  EXPECT_NE(models["calibrated_from"].get<std::string>().find("default.json"), std::string::npos);
  // How, the drift over the measuring, (on a host so busy that every row was flagged
  // noisy, a line saying so,) then one line per row.
  bool all_noisy = false;
  for (const auto& line : models["calibration"]) {
    all_noisy = all_noisy || line.get<std::string>().find("every calibration row was flagged noisy") != std::string::npos;
  }
  ASSERT_EQ(models["calibration"].size(), static_cast<std::size_t>(used) + 2 + (all_noisy ? 1 : 0));
  EXPECT_NE(models["calibration"][1].get<std::string>().find("drift while measuring: ruler"), std::string::npos);
  EXPECT_TRUE(a["drift"]["before"].contains("median_ms")) << a.dump();
  EXPECT_TRUE(a["drift"]["after"].contains("median_ms")) << a.dump();
  const std::string installed = a["installed"].get<std::string>();
  EXPECT_EQ(std::filesystem::path(installed).parent_path(), dir_ / "models");
  const Result p = run("predict --scene " + kData + "/scenes/reference_room.json", env);
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_NE(p.err.find("models: " + installed), std::string::npos) << p.err;
}

}  // namespace

namespace {

// plan where nothing fits says what would: each change with its predicted frame; count
// limits only for the planned variants unless --all.
TEST(PlanCli, WhereNothingFitsItNamesWhatWould) {
  const std::string scene = ::testing::TempDir() + "/frameplan_plan_heavy.json";
  std::ofstream(scene) << R"({"resolution": [1280, 720], "mesh": "car", "objects": 10, "particles": 3000,
      "lights": {"static": 0, "dynamic": 5}, "caster_distance": 20, "budget_fps": 30,
      "effects": {"shadows": "auto", "shading": "auto", "reflection": "auto", "post": "auto", "particles": "auto"}})";
  const std::string models = " --models " + kData + "/models/6aec72d885c7b916.json";
  const Result j = run("plan --json --target-fps 30 --scene " + scene + models);
  ASSERT_EQ(j.status, 0) << j.err;
  const auto doc = nlohmann::json::parse(j.out);
  EXPECT_FALSE(doc["meets_target"].get<bool>());
  ASSERT_FALSE(doc["what_would_fit"].empty());
  for (const auto& r : doc["what_would_fit"]) {
    EXPECT_LE(r["frame"]["frame_ms"].get<double>(), doc["budget_ms"].get<double>()) << r["change"];
  }
  const Result text = run("plan --target-fps 30 --scene " + scene + models);
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_NE(text.out.find("each of these would"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("resolution"), std::string::npos) << text.out;
  EXPECT_EQ(text.out.find("none (even 0 misses)"), std::string::npos) << text.out;
  const Result all = run("plan --json --all --target-fps 30 --scene " + scene + models);
  EXPECT_GT(nlohmann::json::parse(all.out)["limits"].size(), doc["limits"].size());
  std::filesystem::remove(scene);
}

}  // namespace

namespace {

// The report and validate call the rows' machine "this machine" only when it is: rows (or
// models) from another CPU are named, and the text says "the measured machine".
TEST(ValidateCli, NamesTheMeasuredMachineWhenItIsAnotherOne) {
  SKIP_UNDER_SANITIZERS();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("frameplan_elsewhere_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ifstream xeon(kData + "/models/84017e46351272e3.json");
  nlohmann::json other = nlohmann::json::parse(xeon);
  other["cpu_model"] = "Some Other CPU";
  other["machine"] = "Some Other CPU, 64 cores, llvmpipe";
  std::ofstream((dir / "other.json").string()) << other.dump();
  const Result r = run("validate --models " + (dir / "other.json").string());
  std::filesystem::remove_all(dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("not on the machine the rows were measured on (Some Other CPU, 64 cores, llvmpipe)"),
            std::string::npos)
      << r.out.substr(0, 600);
  EXPECT_EQ(r.out.find("this machine"), std::string::npos);
  EXPECT_NE(r.out.find("the measured machine"), std::string::npos);
}

}  // namespace
