// The report folder: written atomically (DIR.tmp renamed; nothing changed on error), every
// relative link of report.md and every image of index.html resolves, and the claims, tables
// and replay sections are there.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <set>
#include <sstream>

#include "frameplan/validate/report.h"
#include "report_synthetic.h"

namespace frameplan::validate {
namespace {

namespace fs = std::filesystem;
using testing::measurements_of;
using testing::ms_for_fps;
using testing::Row;

class ReportFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("frameplan_report_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
    std::vector<Row> rows;
    for (int l : {1, 2, 4, 8, 16}) {
      rows.push_back({"shadows.depth_fail", l, 0, ms_for_fps(200.0 / l)});
      rows.push_back({"shadows.shadow_map", l, 0, ms_for_fps(220.0 / l)});
      rows.push_back({"shadows.chan_durand", l, 0, ms_for_fps(100.0 / l)});
      rows.push_back({"shadows.octree_sse", 0, l, ms_for_fps(280.0 / l)});
    }
    measurements_ = measurements_of(rows);
    in_.context = {"Test CPU, 2 cores", "model", "models.json", "rev", nullptr, "", {}, "", nullptr, "", ""};
    in_.measurements = &measurements_;
    in_.accuracy_note = "No accuracy data (test).";
  }
  void TearDown() override { fs::remove_all(root_); }

  static ReplayReport small_replay() {
    ReplayReport r;
    ScenarioResult s{"X-TEST", "shadows", "x.json", {}};
    for (int i = 0; i < 2; ++i) {
      StepResult st;
      st.claim = "X-TEST step " + std::to_string(i + 1);
      st.expected = "shadow_map";
      st.thesis_selection = "shadow_map";
      st.thesis_match = true;
      st.budget_ms = 1000.0 / 60;
      st.model.available = true;
      st.model.selection = i == 0 ? "shadow_map" : "chan_durand";
      st.real.available = true;
      st.real.selection = "shadow_map";
      // The closed loop's per-evaluation FPS: two evaluations a step.
      st.model.fps_trace = {1000.0 / (10.0 + i), 1000.0 / (20.0 + i)};
      st.real.fps_trace = {80.0, 80.0};
      // The real run measured only shadow_map (chan_durand: not renderable, NaN).
      st.alternatives = {{"shadow_map", 10.0 + i, 12.5},
                         {"chan_durand", 20.0 + i, std::numeric_limits<double>::quiet_NaN()}};
      s.steps.push_back(st);
    }
    r.scenarios.push_back(s);
    r.steps = r.verified = 2;
    return r;
  }

  fs::path root_;
  Measurements measurements_;
  ReportInputs in_;
};

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Targets of Markdown links and images: ](target).
std::vector<std::string> markdown_targets(const std::string& md) {
  std::vector<std::string> out;
  const std::regex link(R"(\]\(([^)]+)\))");
  for (auto it = std::sregex_iterator(md.begin(), md.end(), link); it != std::sregex_iterator();
       ++it) {
    out.push_back((*it)[1]);
  }
  return out;
}

std::vector<std::string> html_attributes(const std::string& html, const std::string& attribute) {
  std::vector<std::string> out;
  const std::regex re(attribute + "=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator();
       ++it) {
    out.push_back((*it)[1]);
  }
  return out;
}

TEST_F(ReportFolder, EveryLinkAndImageResolves) {
  const fs::path dir = root_ / "out";
  in_.replay = nullptr;
  const ReportParts parts = write_report_folder(in_, dir.string());
  EXPECT_EQ(parts.claims.size(), 13u);
  EXPECT_EQ(parts.tables.size(), 12u);
  const std::string md = read(dir / "report.md");
  const std::vector<std::string> targets = markdown_targets(md);
  // Each figure: its SVG, data and script (four shadow figures less the polygon one: one mesh).
  ASSERT_EQ(parts.thesis_figures.figures.size(), 3u);
  ASSERT_GE(targets.size(), 3u * 3);
  for (const std::string& t : targets) {
    EXPECT_EQ(t.find("://"), std::string::npos) << t;  // relative, local
    EXPECT_TRUE(fs::exists(dir / t)) << "broken link in report.md: " << t;
  }
  const std::string html = read(dir / "index.html");
  const auto images = html_attributes(html, "src");
  EXPECT_EQ(images.size(), parts.thesis_figures.figures.size());
  for (const std::string& s : images) EXPECT_TRUE(fs::exists(dir / s)) << s;
  for (const std::string& h : html_attributes(html, "href")) {
    EXPECT_TRUE(fs::exists(dir / h)) << h;
  }
  EXPECT_NE(md.find("| C1 |"), std::string::npos);
  EXPECT_NE(md.find("### T4.13: Post-processing quality selections"), std::string::npos);
  EXPECT_NE(md.find("No accuracy data (test)."), std::string::npos);
  EXPECT_EQ(md.find("## Replay"), std::string::npos);  // `frameplan report`: no replay
  EXPECT_FALSE(fs::exists(root_ / "out.tmp"));
  EXPECT_FALSE(fs::exists(root_ / "out.old"));
}

TEST_F(ReportFolder, ValidateAddsTheReplayWithItsClosedLoopFigure) {
  const ReplayReport replay = small_replay();
  in_.replay = &replay;
  BestFitAgreement fit;
  fit.subsystem = "shading";
  fit.scenes = 4;
  fit.agree = 3;
  fit.examples = {{"320x180 lights=2", "low", "high"}};
  in_.context.best_fit = {fit};
  const fs::path dir = root_ / "out";
  const ReportParts parts = write_report_folder(in_, dir.string());
  ASSERT_EQ(parts.replay_figures.figures.size(), 1u);
  const FigureSpec& f = parts.replay_figures.figures[0];
  EXPECT_EQ(f.file, "fig5_replay_X_TEST");
  // The model's closed loop frame by frame: two evaluations in each of two steps.
  ASSERT_EQ(f.series[0].points.size(), 4u);
  EXPECT_EQ(f.series[0].title, "model: closed loop");
  EXPECT_DOUBLE_EQ(f.series[0].points[1].first, 1.5);  // step 1, second evaluation
  EXPECT_DOUBLE_EQ(f.series[0].points[3].second, 1000.0 / 21.0);
  EXPECT_EQ(f.thesis, "Figs 5.4-5.16");  // not one of the thesis's scenarios
  ASSERT_EQ(f.series.size(), 3u);         // model loop, thesis's selection, real loop
  EXPECT_EQ(f.series[2].title, "real: closed loop");
  EXPECT_DOUBLE_EQ(f.series[2].points[0].second, 80.0);
  EXPECT_DOUBLE_EQ(f.hline, 60.0);
  EXPECT_TRUE(fs::exists(dir / "figures/fig5_replay_X_TEST.svg"));
  const std::string md = read(dir / "report.md");
  EXPECT_NE(md.find("## Replay of the transition scenarios"), std::string::npos);
  EXPECT_NE(md.find("## X-TEST (shadows)"), std::string::npos);
  EXPECT_NE(md.find("| shading | 4 | 3 (75%) | 0 | 0 | 320x180 lights=2: low, best high |"), std::string::npos) << md;
  // The same claims section as `frameplan report` (one writer).
  EXPECT_NE(md.find("## The thesis's claims on this machine"), std::string::npos);
}

TEST_F(ReportFolder, ReplacesTheOldFolderWhole) {
  const fs::path dir = root_ / "out";
  fs::create_directories(dir);
  std::ofstream(dir / "stale.txt") << "from an earlier run";
  write_report_folder(in_, dir.string() + "/");  // a trailing slash names the same folder
  EXPECT_FALSE(fs::exists(dir / "stale.txt"));
  EXPECT_TRUE(fs::exists(dir / "index.html"));
}

TEST_F(ReportFolder, NothingChangesWhenDrawingFails) {
  const fs::path dir = root_ / "out";
  fs::create_directories(dir);
  std::ofstream(dir / "index.html") << "previous report";
  in_.gnuplot = "/bin/false";
  EXPECT_THROW(write_report_folder(in_, dir.string()), std::runtime_error);
  EXPECT_EQ(read(dir / "index.html"), "previous report");
  EXPECT_FALSE(fs::exists(root_ / "out.tmp"));
  // A folder that did not exist is not created either.
  EXPECT_THROW(write_report_folder(in_, (root_ / "fresh").string()), std::runtime_error);
  EXPECT_FALSE(fs::exists(root_ / "fresh"));
  EXPECT_FALSE(fs::exists(root_ / "fresh.tmp"));
}

TEST(ReportHtml, ConvertsImagesLinksAndTables) {
  const std::string html = markdown_to_html(
      "# T\n\n![a <b>](figures/x.svg)\n\n- see [data](figures/x.dat)\n\n| h |\n|---|\n| "
      "**does not hold** |\n");
  EXPECT_NE(html.find("<img src=\"figures/x.svg\" alt=\"a &lt;b&gt;\">"), std::string::npos);
  EXPECT_NE(html.find("<li>see <a href=\"figures/x.dat\">data</a></li>"), std::string::npos);
  EXPECT_NE(html.find("<tr class=\"fail\"><td><strong>does not hold</strong></td></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("data-images-broken"), std::string::npos);
}

}  // namespace
}  // namespace frameplan::validate
