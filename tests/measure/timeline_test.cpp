// Timelines (measure/timeline.h, timeline_runner.h): reading with errors that name the
// JSON path, the renderer's per-frame overrides, and runs in the real renderer (OSMesa
// llvmpipe at 160x90) with the expected light and object counts per frame.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "frameplan/measure/perf_db.h"
#include "frameplan/measure/timeline.h"
#include "frameplan/measure/timeline_runner.h"
#include "frameplan/render/mesh.h"
#include "frameplan/render/renderer.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::measure {
namespace {

const char* kBase = R"("base": { "resolution": [160, 90], "mesh": "car", "objects": 2,
                                  "lights": { "static": 0, "dynamic": 1 }, "caster_distance": 20 })";

std::string timeline_text(const std::string& steps) {
  return std::string("{ \"name\": \"t\", ") + kBase + ", \"warmup_frames\": 1, \"window_frames\": 4, \"steps\": [" +
         steps + "] }";
}

std::string error_of(const std::string& text) {
  try {
    parse_timeline(text, "bad.json");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

TEST(Timeline, StepsCarryTheSceneAfterEachChange) {
  const Timeline t = parse_timeline(timeline_text(R"(
      { "frames": 3 },
      { "frames": 2, "add_lights": { "dynamic": 2, "static": 1 } },
      { "frames": 2, "remove_lights": { "dynamic": 1 } },
      { "frames": 2, "add_objects": 3, "label": "more" },
      { "frames": 2, "remove_objects": 4 },
      { "frames": 2, "caster_distance": 40 },
      { "frames": 4, "move_light": { "dynamic": 1, "to": [10, 20, 0] } },
      { "frames": 5, "camera_path": [ { "frame": 0, "position": [0, 0, -30], "target": [0, 0, 0] },
                                      { "frame": 4, "position": [10, 0, -30], "target": [0, 0, 0], "fov_deg": 50 } ] },
      { "frames": 1, "move_object": { "to": [5, -10, 5] } })"),
                                    "ok.json");
  ASSERT_EQ(t.steps.size(), 9u);
  EXPECT_EQ(t.total_frames(), 3 + 2 + 2 + 2 + 2 + 2 + 4 + 5 + 1);
  const int lights[] = {1, 4, 3, 3, 3, 3, 3, 3, 3};
  const int objects[] = {2, 2, 2, 5, 1, 1, 1, 1, 1};
  for (std::size_t i = 0; i < t.steps.size(); ++i) {
    EXPECT_EQ(t.steps[i].spec.lights(), lights[i]) << i;
    EXPECT_EQ(t.steps[i].spec.objects, objects[i]) << i;
  }
  EXPECT_EQ(t.steps[2].spec.static_lights, 1);
  EXPECT_EQ(t.steps[2].spec.dynamic_lights, 2);
  EXPECT_EQ(t.steps[3].label, "more");
  EXPECT_DOUBLE_EQ(t.steps[5].spec.caster_distance, 40);
  EXPECT_EQ(t.steps[6].change, TimelineChange::kMoveLight);
  EXPECT_FALSE(is_structural(TimelineChange::kMoveLight));
  EXPECT_TRUE(is_structural(TimelineChange::kMoveObject));
  EXPECT_EQ(t.steps[7].camera_path.size(), 2u);
  EXPECT_DOUBLE_EQ(t.steps[7].camera_path[1].fov_deg, 50);
  ASSERT_TRUE(t.steps[8].spec.mesh_position.has_value());
  EXPECT_DOUBLE_EQ((*t.steps[8].spec.mesh_position)[1], -10);
}

TEST(Timeline, BadJsonNamesTheFileAndJsonPath) {
  struct Case {
    std::string steps;
    std::string expected;  // in what()
  };
  const Case cases[] = {
      {R"({ "frames": 2 }, { "frames": 2, "add_lights": { "dynamic": "two" } })",
       "bad.json: steps[1].add_lights.dynamic: expected a whole number"},
      {R"({ "frames": 2, "remove_lights": { "dynamic": 3 } })",
       "bad.json: steps[0].remove_lights.dynamic: cannot remove 3 dynamic lights: there are 1"},
      {R"({ "frames": 0 })", "bad.json: steps[0].frames: expected a whole number in [1, 1000000]"},
      {R"({ "frames": 2, "add_light": { "dynamic": 1 } })", "bad.json: steps[0].add_light: unknown key"},
      {R"({ "frames": 2, "add_objects": 1, "remove_objects": 1 })", "steps[0].remove_objects: one change per step"},
      {R"({ "frames": 2, "move_light": { "dynamic": 1, "to": [0, 0, 0] } })",
       "steps[0].move_light.dynamic: expected a whole number in [0, 0]"},
      {R"({ "frames": 2, "move_light": { "dynamic": 0, "to": [0, 80, 0] } })", "steps[0].move_light.to[1]"},
      {R"({ "frames": 3, "camera_path": [ { "frame": 2, "position": [0,0,0], "target": [0,0,1] },
                                          { "frame": 1, "position": [0,0,0], "target": [0,0,1] } ] })",
       "steps[0].camera_path[1].frame: expected frames in increasing order"},
      {R"({ "frames": 2, "caster_distance": 500 })", "steps[0].caster_distance: the scene after this change is invalid"},
      {R"({ "frames": 2, "add_lights": { "dynamic": 2000 } })", "steps[0].add_lights.dynamic"},
  };
  for (const Case& c : cases) {
    const std::string what = error_of(timeline_text(c.steps));
    EXPECT_NE(what.find(c.expected), std::string::npos) << "got: " << what;
  }
  EXPECT_NE(error_of("{ \"name\": \"t\", \"steps\": [ { \"frames\": 1 } ").find("bad.json: not valid JSON"),
            std::string::npos);
  EXPECT_NE(error_of(R"({ "name": "t", "steps": [] })").find("bad.json: steps: expected a non-empty array"),
            std::string::npos);
  EXPECT_NE(error_of(R"({ "name": "t", "base": { "objects": -1 }, "steps": [ { "frames": 1 } ] })")
                .find("bad.json: base.objects"),
            std::string::npos);
  EXPECT_THROW(load_timeline("/nonexistent/timeline.json"), std::invalid_argument);
}

TEST(Timeline, ShippedTimelinesRead) {
  int read = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(FRAMEPLAN_SOURCE_DIR) + "/data/timelines")) {
    if (entry.path().extension() != ".json") continue;
    const Timeline t = load_timeline(entry.path().string());
    EXPECT_GT(t.total_frames(), 0) << entry.path();
    ++read;
  }
  EXPECT_GE(read, 1);
}

// The renderer hook the timelines use: overriding with what the script says changes
// nothing; another camera or a pinned light changes the image.
TEST(FrameOverrides, ReplaceTheScriptsCameraAndLights) {
  scene::SceneSpec spec = scene::parse_scene(
      R"({ "resolution": [160, 90], "mesh": "car", "objects": 1, "lights": { "static": 0, "dynamic": 2 } })", "spec");
  auto platform = render::create_platform(render::PlatformKind::kOsmesa);
  render::Renderer renderer(*platform, spec, render::load_mesh(spec.mesh));
  renderer.render_frame(7);
  const render::Image plain = renderer.read_image();

  render::Renderer::FrameOverrides same;
  same.has_camera = true;
  same.camera = renderer.script().camera(7);
  std::vector<render::PointLight> lights(2);
  renderer.script().lights(7, lights);
  same.light_pinned = {1, 1};
  same.light_positions = {lights[0].position, lights[1].position};
  renderer.set_frame_overrides(&same);
  renderer.render_frame(7);
  EXPECT_EQ(render::compare_images(renderer.read_image(), plain).max_channel_diff, 0);

  render::Renderer::FrameOverrides moved = same;
  moved.light_positions[1] = lights[1].position + glm::vec3(0, -15, 0);
  renderer.set_frame_overrides(&moved);
  renderer.render_frame(7);
  EXPECT_GT(render::compare_images(renderer.read_image(), plain).differing_share, 0.01);

  render::Renderer::FrameOverrides camera = same;
  camera.camera = renderer.script().camera(120);  // the script's camera half a swing later
  renderer.set_frame_overrides(&camera);
  renderer.render_frame(7);
  EXPECT_GT(render::compare_images(renderer.read_image(), plain).differing_share, 0.01);

  render::Renderer::FrameOverrides wrong;
  wrong.light_pinned = {1};
  wrong.light_positions = {glm::vec3(0.0f)};
  EXPECT_THROW(renderer.set_frame_overrides(&wrong), std::invalid_argument);
  renderer.set_frame_overrides(nullptr);
  renderer.render_frame(7);
  EXPECT_EQ(render::compare_images(renderer.read_image(), plain).max_channel_diff, 0);
}

TEST(TimelineRun, AddingAndRemovingLightsGivesTheLightCountsPerFrame) {
  const Timeline t = parse_timeline(timeline_text(R"(
      { "frames": 3 },
      { "frames": 3, "add_lights": { "dynamic": 2 } },
      { "frames": 2, "add_lights": { "static": 1 } },
      { "frames": 3, "remove_lights": { "dynamic": 2 } },
      { "frames": 3, "move_light": { "dynamic": 0, "to": [0, 30, 0] } },
      { "frames": 2, "add_objects": 2 },
      { "frames": 3, "camera_path": [ { "frame": 0, "position": [0, 0, -30], "target": [0, 0, 0] },
                                      { "frame": 2, "position": [10, 0, -30], "target": [0, 0, 0] } ] })"),
                                    "run.json");
  const TimelineRun run = run_timeline(t, {});
  ASSERT_EQ(run.frames.size(), static_cast<std::size_t>(t.total_frames()));
  const int expected_lights[] = {1, 1, 1, 3, 3, 3, 4, 4, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2};
  const int expected_objects[] = {2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 4, 4, 4, 4, 4};
  ASSERT_EQ(std::size(expected_lights), run.frames.size());
  const double cpu_limit = 100.0 * run.cores * 1.01;  // 1%: clock reads are not simultaneous
  for (std::size_t i = 0; i < run.frames.size(); ++i) {
    const TimelineFrame& f = run.frames[i];
    EXPECT_EQ(f.frame, static_cast<std::int64_t>(i));
    EXPECT_EQ(f.lights, expected_lights[i]) << "frame " << i;
    EXPECT_EQ(f.objects, expected_objects[i]) << "frame " << i;
    // One lit pass per light, each with fragments.
    EXPECT_GT(f.counters.fragments_lighting, 0) << "frame " << i;
    EXPECT_GT(f.frame_ms, 0);
    EXPECT_GE(f.cpu_percent, 0.0);
    EXPECT_LE(f.cpu_percent, cpu_limit) << "frame " << i;
    EXPECT_LE(f.cpu_window.cpu_percent_min, f.cpu_window.cpu_percent_avg + 1e-9);
    EXPECT_LE(f.cpu_window.cpu_percent_avg, f.cpu_window.cpu_percent_max + 1e-9);
    EXPECT_LE(f.cpu_window.cpu_percent_max, cpu_limit);
    EXPECT_GE(f.gpu_busy_ms, 0.0);
    EXPECT_GE(f.gpu_threads_cpu_ms, 0.0);
  }
  // Builds: the first, three light changes and the object change; the CPU window restarts
  // after each, so the first frame after a build has a window of one frame.
  EXPECT_EQ(run.rebuilds, 5);
  EXPECT_EQ(run.frames[3].cpu_window.intervals, 1);
  EXPECT_EQ(run.frames[5].cpu_window.intervals, 3);
  EXPECT_EQ(run.frames[5].segment, 1);
  // The camera path: the override's keyframes at the step's first and last frame.
  EXPECT_FLOAT_EQ(static_cast<float>(run.frames[16].camera_position[0]), 0.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(run.frames[17].camera_position[0]), 5.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(run.frames[18].camera_position[0]), 10.0f);

  const std::vector<TimelineStepSummary> steps = summarize_steps(t, run);
  ASSERT_EQ(steps.size(), t.steps.size());
  EXPECT_EQ(steps[1].lights, 3);
  EXPECT_EQ(steps[1].frames, 3);
  EXPECT_GT(steps[1].frame_ms.median, 0);
}

TEST(TimelineRun, BenchWritesOneSamplePerFrameIntoTheDatabase) {
  const Timeline t = parse_timeline(timeline_text(R"(
      { "frames": 4 }, { "frames": 3, "add_lights": { "dynamic": 1 } })"),
                                    "db.json");
  const std::string db_path = ::testing::TempDir() + "/frameplan_timeline_test.sqlite";
  std::filesystem::remove(db_path);
  TimelineBenchOptions o;
  o.db_path = db_path;
  o.git_revision = "test";
  o.command_line = "timeline_test";
  std::ostringstream progress;
  const TimelineBenchReport r = run_timeline_bench(t, o, progress);
  EXPECT_EQ(r.configurations, 2);
  EXPECT_EQ(r.samples, 7);
  const PerfDb db = PerfDb::open(db_path, PerfDb::Mode::kReadOnly);
  EXPECT_EQ(db.count_configurations(), 2);
  EXPECT_EQ(db.count_samples(), 7);
  int frame_summaries = 0;
  for (const FlatSummary& s : db.summaries()) {
    EXPECT_EQ(s.configuration.variant, "timeline");
    EXPECT_NE(s.summary.metric, "frame_ms");  // the fits' metric is left to sweeps
    if (s.summary.metric == "timeline.frame_ms") {
      ++frame_summaries;
      EXPECT_EQ(s.configuration.lights, s.configuration.config_key.find("segment=0") != std::string::npos ? 1 : 2);
    }
  }
  EXPECT_EQ(frame_summaries, 2);
  std::filesystem::remove(db_path);
}

}  // namespace
}  // namespace frameplan::measure
