// The golden-image check the render tests share: <dir>/<name>.scene.json rendered as
// `frameplan run` renders it (run_scene: frame `frame` of <name>.tolerance.json, on its
// platform, the spec's own effects) against <dir>/<name>.png, within the tolerance file's
// slack, max_differing_share and max_channel_diff. A failing image is written to the test
// temp folder and named in the failure. The check only compares: on purpose,
// scripts/regenerate_goldens.sh rewrites the images.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "frameplan/render/image.h"
#include "frameplan/render/run.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::render::testing {

// Returns the run (for further checks on it); `tag` keeps failing images apart.
inline RunSummary expect_matches_golden(const std::string& dir, const std::string& name,
                                        const std::string& tag) {
  const scene::SceneSpec spec = scene::load_scene_file(dir + name + ".scene.json");
  std::ifstream tolerance_file(dir + name + ".tolerance.json");
  EXPECT_TRUE(tolerance_file) << name << ".tolerance.json missing";
  if (!tolerance_file) return {};
  const nlohmann::json tolerance = nlohmann::json::parse(tolerance_file);
  const auto platform = parse_platform(tolerance.at("platform").get<std::string>());
  EXPECT_TRUE(platform.has_value()) << name;
  if (!platform) return {};
  const Image golden = read_png(dir + name + ".png");
  RunOptions options;
  options.platform = *platform;
  options.frames = 1;
  options.warmup = tolerance.at("frame").get<int>();  // the timed frame is frame `frame`
  options.keep_image = true;
  RunSummary s = run_scene(spec, options);
  const ImageDiff d = compare_images(s.image, golden, tolerance.at("slack").get<int>());
  const std::string actual = ::testing::TempDir() + "/frameplan_golden_" + tag + "_" + name + ".png";
  const std::string hint = "\n  rendered image: " + actual +
                           "\n  if the change is intended, run scripts/regenerate_goldens.sh "
                           "and review the new images";
  if (!d.same_size || d.differing_share > tolerance.at("max_differing_share").get<double>() ||
      d.max_channel_diff > tolerance.at("max_channel_diff").get<int>()) {
    write_png(s.image, actual);
  }
  EXPECT_TRUE(d.same_size) << name << ": " << s.image.width << "x" << s.image.height
                           << " vs golden " << golden.width << "x" << golden.height << hint;
  EXPECT_LE(d.differing_share, tolerance.at("max_differing_share").get<double>())
      << name << ": share of pixels differing by more than the slack" << hint;
  EXPECT_LE(d.max_channel_diff, tolerance.at("max_channel_diff").get<int>())
      << name << ": largest channel difference" << hint;
  return s;
}

}  // namespace frameplan::render::testing
