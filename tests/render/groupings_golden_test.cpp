// Golden images of every quality grouping (issue 6): data/golden/groupings/<name>.scene.json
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

namespace frameplan::render {
namespace {

const std::string kGoldenDir = std::string(FRAMEPLAN_SOURCE_DIR) + "/data/golden/groupings/";

class GroupingGolden : public ::testing::TestWithParam<const char*> {};

TEST_P(GroupingGolden, MatchesWithinTolerance) {
  const std::string name = GetParam();
  const scene::SceneSpec spec = scene::load_scene_file(kGoldenDir + name + ".scene.json");
  std::ifstream tolerance_file(kGoldenDir + name + ".tolerance.json");
  ASSERT_TRUE(tolerance_file) << name << ".tolerance.json missing";
  const nlohmann::json tolerance = nlohmann::json::parse(tolerance_file);
  const auto platform = parse_platform(tolerance.at("platform").get<std::string>());
  ASSERT_TRUE(platform.has_value());
  const Image golden = read_png(kGoldenDir + name + ".png");

  std::unique_ptr<Platform> p = create_platform(*platform);
  Renderer r(*p, spec, load_mesh(spec.mesh));
  r.render_frame(tolerance.at("frame").get<std::int64_t>());
  const Image image = r.read_image();
  const ImageDiff d = compare_images(image, golden, tolerance.at("slack").get<int>());
  const std::string actual = ::testing::TempDir() + "/frameplan_golden_groupings_" + name + ".png";
  const std::string hint = "\n  rendered image: " + actual +
                           "\n  if the change is intended, run scripts/regenerate_goldens.sh "
                           "and review the new images";
  if (!d.same_size || d.differing_share > tolerance.at("max_differing_share").get<double>() ||
      d.max_channel_diff > tolerance.at("max_channel_diff").get<int>()) {
    write_png(image, actual);
  }
  ASSERT_TRUE(d.same_size) << name << hint;
  EXPECT_LE(d.differing_share, tolerance.at("max_differing_share").get<double>())
      << name << ": share of pixels differing by more than the slack" << hint;
  EXPECT_LE(d.max_channel_diff, tolerance.at("max_channel_diff").get<int>())
      << name << ": largest channel difference" << hint;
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
