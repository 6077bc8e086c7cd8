// The figures: which are drawn from which rows, the gnuplot script and data file, SVG
// output, the missing-tool error, and the accuracy JSON reader.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "frameplan/validate/figures.h"
#include "frameplan/validate/figures_accuracy.h"
#include "frameplan/validate/live.h"
#include "report_synthetic.h"

namespace frameplan::validate {
namespace {

namespace fs = std::filesystem;
using testing::measurements_of;
using testing::Row;

class FiguresTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("frameplan_figures_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<Row> shadow_rows() {
  std::vector<Row> rows;
  for (int l : {1, 2, 4, 8, 16}) {
    rows.push_back({"shadows.depth_fail", l, 0, 2.0 * l});
    rows.push_back({"shadows.chan_durand", l, 0, 3.0 * l});
    rows.push_back({"shadows.octree_sse", 0, l, 1.5 * l});
  }
  rows.push_back({"shadows.depth_fail", 1, 0, 1.0, "tiger", 1, 0, 599});
  return rows;
}

TEST_F(FiguresTest, ThesisFiguresFollowTheRows) {
  const FigureSet set = thesis_figures(measurements_of(shadow_rows()));
  std::vector<std::string> files;
  for (const FigureSpec& f : set.figures) files.push_back(f.file);
  EXPECT_EQ(files, (std::vector<std::string>{"fig4_3_octree_vs_depth_fail", "fig4_5_shadows_1_8",
                                             "fig4_6_shadows_8_16", "fig_polygons_shadows"}));
  // 4.5: 1-8 lights only, depth_fail and chan_durand (octree has static rows only).
  const FigureSpec& f45 = set.figures[1];
  ASSERT_EQ(f45.series.size(), 2u);
  EXPECT_EQ(f45.series[0].title, "depth_fail");
  ASSERT_EQ(f45.series[0].points.size(), 4u);
  EXPECT_DOUBLE_EQ(f45.series[0].points[3].first, 8);
  EXPECT_DOUBLE_EQ(f45.series[0].points[3].second, 1000.0 / 16.0);  // FPS of 16 ms
  // Polygons: depth_fail on the tiger (599) and the battleship (9664).
  ASSERT_EQ(set.figures[3].series.size(), 1u);
  EXPECT_DOUBLE_EQ(set.figures[3].series[0].points[0].first, 599);
  // Every other thesis figure is listed as not measured, none silently dropped.
  EXPECT_EQ(set.missing.size(), 11u);  // 4.7-4.12, 4.15, 4.13a/b, 4.14a/b
  for (const MissingFigure& m : set.missing) EXPECT_EQ(m.why, "not measured on this machine");
}

TEST_F(FiguresTest, DataFileHasOneBlockPerSeries) {
  FigureSpec f;
  f.series = {{"a", {{1, 2}, {3, 4}}, false}, {"b", {{5, 6}}, false}};
  EXPECT_EQ(data_file_text(f), "# a\n1 2\n3 4\n\n\n# b\n5 6\n");
  f.title = "say \"hi\"";
  f.hline = 60;
  f.hline_title = "budget";
  const std::string script = gnuplot_script(f, "x.dat", "x.svg");
  EXPECT_NE(script.find("set terminal svg"), std::string::npos);
  EXPECT_NE(script.find("set output \"x.svg\""), std::string::npos);
  EXPECT_NE(script.find("set title \"say \\\"hi\\\"\""), std::string::npos);
  EXPECT_NE(script.find("\"x.dat\" index 1 using 1:2"), std::string::npos);
  EXPECT_NE(script.find("60 with lines"), std::string::npos);
}

TEST_F(FiguresTest, GnuplotDrawsValidSvg) {
  const FigureSet set = thesis_figures(measurements_of(shadow_rows()));
  draw_figures(set.figures, dir_.string(), find_gnuplot());
  for (const FigureSpec& f : set.figures) {
    const fs::path svg = dir_ / (f.file + ".svg");
    ASSERT_TRUE(fs::exists(svg)) << svg;
    const std::string text = read(svg);
    EXPECT_TRUE(text.rfind("<?xml", 0) == 0 || text.rfind("<svg", 0) == 0) << svg;
    EXPECT_NE(text.find("</svg>"), std::string::npos) << svg;  // complete, not truncated
    EXPECT_TRUE(fs::exists(dir_ / (f.file + ".dat")));
    EXPECT_TRUE(fs::exists(dir_ / (f.file + ".gp")));
    EXPECT_FALSE(fs::exists(dir_ / (f.file + ".log")));
  }
}

// Two steps of a live run: 3 frames at low, a switch to high (its stall on the next frame),
// then a second step that starts where the first ended.
std::vector<LiveScenarioRun> live_runs() {
  LiveScenarioRun sc;
  sc.id = "X-SQ";
  sc.subsystem = "shading";
  for (int step = 0; step < 2; ++step) {
    LiveStepRun st;
    st.claim = "X-SQ step " + std::to_string(step + 1);
    st.run.budget_ms = 1000.0 / 60.0;
    for (int i = 0; i < 4; ++i) {
      LiveFrame f;
      f.frame = i;
      const bool high = step == 1 || i >= 2;
      f.frame_ms = high ? 20.0 : 10.0;
      if (step == 0 && i == 2) f.stall_ms = 5.0, f.frame_ms += 5.0;
      f.selection["shading"] = high ? "high" : "low";
      st.run.frames.push_back(f);
    }
    sc.steps.push_back(st);
  }
  return {sc};
}

TEST_F(FiguresTest, LiveFiguresDrawEveryFrameAndMarkTheSelectionWhereItChanges) {
  const FigureSet set = live_figures(live_runs());
  ASSERT_EQ(set.figures.size(), 1u);
  const FigureSpec& f = set.figures[0];
  EXPECT_EQ(f.thesis, "Figs 5.8, 5.9");
  EXPECT_EQ(f.file, "fig5_live_X_SQ");
  ASSERT_EQ(f.series.size(), 2u);
  ASSERT_EQ(f.series[0].points.size(), 8u);  // every frame of both steps
  EXPECT_DOUBLE_EQ(f.series[0].points[0].first, 1.0);
  EXPECT_DOUBLE_EQ(f.series[0].points[0].second, 100.0);
  EXPECT_DOUBLE_EQ(f.series[0].points[2].second, 40.0);  // the stall is in the frame
  EXPECT_DOUBLE_EQ(f.series[0].points[4].first, 2.0);
  // The first frame and the switch, not the second step's start (nothing changed there).
  EXPECT_EQ(f.series[1].point_labels, (std::vector<std::string>{"low", "high"}));
  ASSERT_EQ(f.series[1].points.size(), 2u);
  EXPECT_DOUBLE_EQ(f.series[1].points[1].first, 1.5);
  EXPECT_NEAR(f.hline, 60.0, 1e-9);
  EXPECT_NE(data_file_text(f).find("1.5 40 \"high\""), std::string::npos) << data_file_text(f);
  EXPECT_NE(gnuplot_script(f, "d.dat", "d.svg").find("using 1:2:3 with labels"), std::string::npos);
  draw_figures(set.figures, dir_.string(), find_gnuplot());
  const std::string svg = read(dir_ / "fig5_live_X_SQ.svg");
  EXPECT_NE(svg.find("high"), std::string::npos);  // the label is drawn
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
}

TEST_F(FiguresTest, MissingGnuplotNamesTheToolAndPackage) {
  ASSERT_EQ(::setenv("FRAMEPLAN_GNUPLOT", (dir_ / "no-such-gnuplot").c_str(), 1), 0);
  try {
    find_gnuplot();
    ADD_FAILURE() << "expected ToolMissing";
  } catch (const ToolMissing& e) {
    EXPECT_NE(std::string(e.what()).find("gnuplot"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("gnuplot-nox"), std::string::npos);
  }
  ::unsetenv("FRAMEPLAN_GNUPLOT");
  // ToolMissing is bad input to the CLI (exit 2).
  static_assert(std::is_base_of_v<std::invalid_argument, ToolMissing>);
}

TEST_F(FiguresTest, GnuplotFailureIsReported) {
  // `false` runs and exits 1 without drawing anything.
  FigureSpec f;
  f.file = "broken";
  f.series = {{"a", {{1, 2}}, false}};
  EXPECT_THROW(draw_figures({f}, dir_.string(), "/bin/false"), std::runtime_error);
}

TEST(AccuracyJson, ReadsShadowAndSimulationDocuments) {
  const AccuracySubsystem s = parse_accuracy_json(
      R"({"subsystem":"shadows","algorithms":[{"variant":"shadows.mccool","mismatch_share":0.01,
          "shadow":{"iou":0.75,"recall":0.8},"frame_ms":4.5,"lights":[],"extra":1}]})",
      "shadows.json");
  ASSERT_EQ(s.points.size(), 1u);
  EXPECT_EQ(s.points[0].variant, "shadows.mccool");
  EXPECT_DOUBLE_EQ(s.points[0].error, 0.25);  // 1 - IoU, not the image-wide share
  EXPECT_DOUBLE_EQ(s.points[0].cost_ms, 4.5);
  const AccuracySubsystem p = parse_accuracy_json(
      R"json({"subsystem":"physics","levels":[{"variant":"physics.cpu.low","error":0.2,
          "error_measure":"RMS position error (m)","time_per_step_ms":0.5}]})json",
      "physics.json");
  EXPECT_EQ(p.error_measure, "RMS position error (m)");
  EXPECT_DOUBLE_EQ(p.points[0].cost_ms, 0.5);
  const FigureSet figures = accuracy_figures({s, p});
  ASSERT_EQ(figures.figures.size(), 2u);
  EXPECT_EQ(figures.figures[1].file, "accuracy_physics");
}

// A shadow algorithm measured at several map sizes: its points leave the scatter and make
// a second chart, a line per algorithm through its sizes in order of cost.
TEST(AccuracyJson, MapSizeSeriesMakeTheirOwnChart) {
  const AccuracySubsystem s = parse_accuracy_json(
      R"({"subsystem":"shadows","algorithms":[
          {"variant":"shadows.depth_fail","shadow":{"iou":0.99},"frame_ms":3},
          {"variant":"shadows.shadow_map","map_size":2048,"shadow":{"iou":0.98},"frame_ms":9},
          {"variant":"shadows.shadow_map","map_size":128,"shadow":{"iou":0.80},"frame_ms":2}]})",
      "series.json");
  ASSERT_EQ(s.points.size(), 3u);
  EXPECT_EQ(s.points[1].map_size, 2048);
  const FigureSet figures = accuracy_figures({s});
  ASSERT_EQ(figures.figures.size(), 2u);
  EXPECT_EQ(figures.figures[0].series.size(), 1u);  // depth_fail only
  const FigureSpec& series = figures.figures[1];
  EXPECT_EQ(series.file, "accuracy_shadows_map_size");
  ASSERT_EQ(series.series.size(), 1u);
  ASSERT_EQ(series.series[0].points.size(), 2u);
  EXPECT_DOUBLE_EQ(series.series[0].points[0].first, 2.0);  // x ascending
  EXPECT_NEAR(series.series[0].points[0].second, 0.20, 1e-12);
  EXPECT_NE(series.caption.find("128, 2048"), std::string::npos) << series.caption;
  EXPECT_THROW(parse_accuracy_json(R"({"subsystem":"shadows","algorithms":[{"variant":"x",
                   "map_size":1.5,"shadow":{"iou":1},"frame_ms":1}]})", "bad.json"),
               std::invalid_argument);
}

TEST(AccuracyJson, BadDocumentsNameFileAndPath) {
  const auto message = [](const std::string& text) {
    try {
      parse_accuracy_json(text, "acc.json");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("[1]"), "acc.json: expected the JSON object `frameplan accuracy --json` prints");
  EXPECT_EQ(message(R"({"subsystem":"shadows","algorithms":[{"variant":"x","frame_ms":1}]})"),
            "acc.json: $.algorithms[0].shadow: expected an object with the shadow's iou");
  EXPECT_EQ(message(R"({"subsystem":"shadows","algorithms":[{"variant":"x","shadow":{},"frame_ms":1}]})"),
            "acc.json: $.algorithms[0].shadow.iou: expected a number");
  EXPECT_EQ(message(R"({"subsystem":"sound"})"),
            "acc.json: $.subsystem: expected shadows, physics or particles, got \"sound\"");
}

}  // namespace
}  // namespace frameplan::validate
