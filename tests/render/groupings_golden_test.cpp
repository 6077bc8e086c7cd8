// Golden images of every quality grouping: data/golden/groupings/<name>.scene.json
// rendered (frame 2, OSMesa, default RendererOptions, as `frameplan run` renders it)
// against <name>.png within <name>.tolerance.json. The test only compares; on purpose,
// scripts/regenerate_goldens.sh rewrites the images.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "frameplan/render/image_metrics.h"
#include "frameplan/render/platform.h"
#include "frameplan/render/renderer.h"
#include "frameplan/scene/scene_json.h"
#include "golden_check.h"

namespace frameplan::render {
namespace {

const std::string kGoldenDir = std::string(FRAMEPLAN_SOURCE_DIR) + "/data/golden/groupings/";

class GroupingGolden : public ::testing::TestWithParam<const char*> {};

TEST_P(GroupingGolden, MatchesWithinTolerance) {
  testing::expect_matches_golden(kGoldenDir, GetParam(), "groupings");
}

INSTANTIATE_TEST_SUITE_P(Groupings, GroupingGolden,
                         ::testing::Values("shading_low", "shading_medium", "shading_high",
                                           "shading_very_high", "illumination_low",
                                           "illumination_high", "reflection_low",
                                           "reflection_medium", "reflection_high", "post_low",
                                           "post_medium", "post_high"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           return std::string(info.param);
                         });

// The groupings of one subsystem differ from each other (each level does something the
// image shows), measured as SSIM against the golden of the next level.
TEST(GroupingGolden, LevelsOfASubsystemDiffer) {
  const std::vector<std::vector<std::string>> subsystems = {
      {"shading_low", "shading_medium", "shading_high", "shading_very_high"},
      {"illumination_low", "illumination_high"},
      {"reflection_low", "reflection_medium", "reflection_high"},
      {"post_low", "post_medium", "post_high"}};
  for (const auto& levels : subsystems) {
    for (std::size_t i = 0; i + 1 < levels.size(); ++i) {
      const Image a = read_png(kGoldenDir + levels[i] + ".png");
      const Image b = read_png(kGoldenDir + levels[i + 1] + ".png");
      EXPECT_LT(psnr(a, b), 60.0) << levels[i] << " vs " << levels[i + 1];
    }
  }
}

}  // namespace
}  // namespace frameplan::render
