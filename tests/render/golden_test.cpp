// Golden images: each data/golden/render/<name>.scene.json rendered (frame 2, OSMesa)
// against <name>.png within <name>.tolerance.json. The test only compares; on purpose,
// scripts/regenerate_goldens.sh rewrites the images.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "frameplan/render/platform.h"
#include "frameplan/render/renderer.h"
#include "frameplan/scene/scene_json.h"
#include "golden_check.h"

namespace frameplan::render {
namespace {

const std::string kGoldenDir = std::string(FRAMEPLAN_SOURCE_DIR) + "/data/golden/render/";

class Golden : public ::testing::TestWithParam<const char*> {};

TEST_P(Golden, MatchesWithinTolerance) {
  testing::expect_matches_golden(kGoldenDir, GetParam(), "render");
}

INSTANTIATE_TEST_SUITE_P(Render, Golden,
                         ::testing::Values("battleship_two_lights", "tiger_herd", "car_ambient",
                                           "shapes_placed"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           return std::string(info.param);
                         });

}  // namespace
}  // namespace frameplan::render
