// The regenerated Tables 4.2-4.13: every table present, measured numbers where rows exist,
// "not measured on this machine" where they do not, and the picks of T4.2 from the numbers.
#include <gtest/gtest.h>

#include "frameplan/validate/tables.h"
#include "report_synthetic.h"

namespace frameplan::validate {
namespace {

using testing::measurements_of;
using testing::ms_for_fps;
using testing::Row;

const ReportTable& table(const std::vector<ReportTable>& all, const std::string& id) {
  for (const ReportTable& t : all) {
    if (t.id == id) return t;
  }
  throw std::runtime_error("no table " + id);
}

TEST(RegeneratedTables, AllTwelveTablesInOrder) {
  const auto all = thesis_tables(measurements_of({}));
  ASSERT_EQ(all.size(), 12u);
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].id, "T4." + std::to_string(i + 2));
    for (const auto& row : all[i].rows) EXPECT_EQ(row.size(), all[i].header.size()) << all[i].id;
  }
}

TEST(RegeneratedTables, UnmeasuredVariantsSaySoAndInventNothing) {
  const auto all = thesis_tables(measurements_of({{"shadows.shadow_map", 4, 0, 10}}));
  const ReportTable& t43 = table(all, "T4.3");
  ASSERT_EQ(t43.rows.size(), 4u);  // Low, Medium, High, Very High
  for (const auto& row : t43.rows) {
    EXPECT_EQ(row[2], kNotMeasured);
    EXPECT_EQ(row[3], "no models file");
  }
  const ReportTable& t42 = table(all, "T4.2");
  // Thakur has no rows: its row says so in both measured columns.
  bool thakur = false;
  for (const auto& row : t42.rows) {
    if (row[0].find("Thakur") == std::string::npos) continue;
    thakur = true;
    EXPECT_EQ(row[3], kNotMeasured);
    EXPECT_EQ(row[4], kNotMeasured);
  }
  EXPECT_TRUE(thakur);
}

TEST(RegeneratedTables, ShadowPicksComeFromTheMeasurements) {
  // 4 and 8 lights: shadow mapping fastest (the thesis's 3-13 far row agrees); at 16 Chan &
  // Durand fastest (the >= 14 row agrees).
  const auto m = measurements_of({{"shadows.shadow_map", 4, 0, ms_for_fps(90)},
                                  {"shadows.chan_durand", 4, 0, ms_for_fps(80)},
                                  {"shadows.shadow_map", 8, 0, ms_for_fps(50)},
                                  {"shadows.chan_durand", 8, 0, ms_for_fps(45)},
                                  {"shadows.shadow_map", 16, 0, ms_for_fps(20)},
                                  {"shadows.chan_durand", 16, 0, ms_for_fps(25)}});
  const auto all = thesis_tables(m);
  const ReportTable& t = table(all, "T4.2");
  int checked = 0;
  for (const auto& row : t.rows) {
    if (row[1] == "> 2 and < 14 dynamic lights, casters far") {
      EXPECT_EQ(row[3], "4: 90, 8: 50");
      EXPECT_EQ(row[4], "fastest measured: 4: shadow_map, 8: shadow_map");
      EXPECT_EQ(row[5], "yes");
      ++checked;
    }
    if (row[1] == ">= 14 dynamic lights, near or far") {
      EXPECT_EQ(row[3], "16: 25");
      EXPECT_EQ(row[5], "yes");
      ++checked;
    }
    if (row[1] == "<= 8 dynamic lights, high quality, casters near") {
      // Chan & Durand is the only high-quality algorithm measured: it is picked.
      EXPECT_EQ(row[5], "yes");
      ++checked;
    }
  }
  EXPECT_EQ(checked, 3);
}

TEST(RegeneratedTables, DisagreementIsMarked) {
  const auto m = measurements_of({{"shadows.shadow_map", 16, 0, ms_for_fps(30)},
                                  {"shadows.chan_durand", 16, 0, ms_for_fps(25)}});
  const auto all = thesis_tables(m);
  for (const auto& row : table(all, "T4.2").rows) {
    if (row[1] == ">= 14 dynamic lights, near or far") {
      EXPECT_EQ(row[4], "fastest measured: 16: shadow_map");
      EXPECT_EQ(row[5], "**NO**");
    }
  }
}

TEST(RegeneratedTables, ScreenshotCellsLinkTheRenderedImages) {
  TableOptions o;
  o.screenshots_requested = true;
  o.screenshots["shadows.chan_durand"] = "screenshots/shadows.chan_durand.png";
  const auto all = thesis_tables(measurements_of({{"shadows.chan_durand", 1, 0, 10}}), o);
  const auto& rows = table(all, "T4.2").rows;
  EXPECT_EQ(rows[1].back(), "![chan_durand](screenshots/shadows.chan_durand.png)");
  EXPECT_EQ(rows[0].back(), "not rendered by this build");  // octree_sse: none given
  EXPECT_EQ(table(all, "T4.3").rows[0].back(), "not rendered by this build");
}

TEST(RegeneratedTables, ParticleGroupsListEveryDevice) {
  const auto m = measurements_of({{"particles.cpu.high", 1, 0, ms_for_fps(100), "battleship", 1,
                                   1500},
                                  {"particles.gpu.high", 1, 0, ms_for_fps(200), "battleship", 1,
                                   1500}});
  const auto all = thesis_tables(m);
  const ReportTable& t = table(all, "T4.10");
  EXPECT_EQ(t.rows[2][0], "High");
  EXPECT_EQ(t.rows[2][2], "cpu.high 1500: 100; gpu.high 1500: 200");
  EXPECT_EQ(t.rows[3][2], kNotMeasured);
}

}  // namespace
}  // namespace frameplan::validate
