// frameplan accuracy --scene S [--subsystem shadows|shading|illumination|reflection|post|
//                                physics|particles] [--variants a,b,...]
// [--frame N]
//                    [--frames N] [--resolution WxH] [--platform osmesa|egl] [--json]
// Per shadow algorithm: the share of pixels whose lit/shadowed state differs from the CPU
// ray-cast reference (render/shadows/accuracy.h), the worst light's share and the frame
// time, so accuracy can be plotted against time (CLAIMS.md SH, C3-C6). --subsystem physics
// or particles hands over to cli/accuracy_sim.h. --subsystem shading, illumination,
// reflection or post: per quality grouping, PSNR and SSIM against the subsystem's highest
// grouping beside the median frame time (render/shading/grouping_accuracy.h; issue 6).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "accuracy_sim.h"
#include "command.h"
#include "frameplan/render/platform.h"
#include "frameplan/render/shading/grouping_accuracy.h"
#include "frameplan/render/shadows/accuracy.h"
#include "frameplan/render/shadows/factory.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::cli {
namespace {

struct AccuracyCommandOptions {
  std::string scene;
  std::string subsystem = "shadows";
  std::vector<std::string> variants;
  std::string resolution;
  std::string platform = "osmesa";
  int frame = 2;
  int frames = 5;
  bool json = false;
};

void apply_resolution(const AccuracyCommandOptions& opt, scene::SceneSpec& spec) {
  if (!opt.resolution.empty()) {
    int w = 0, h = 0;
    char x = 0, rest = 0;
    std::istringstream in(opt.resolution);
    if (!(in >> w >> x >> h) || x != 'x' || in >> rest || w < 1 || h < 1 || w > 16384 ||
        h > 16384) {
      throw std::invalid_argument("--resolution " + opt.resolution +
                                  ": expected WIDTHxHEIGHT, e.g. 240x135");
    }
    spec.width = w;
    spec.height = h;
  }
}

// The quality groupings: PSNR and SSIM against the highest grouping, and frame time.
int run_grouping_accuracy(const AccuracyCommandOptions& opt, scene::Subsystem subsystem) {
  if (opt.scene.empty()) throw std::invalid_argument("--subsystem " + opt.subsystem + " needs --scene");
  scene::SceneSpec spec = scene::load_scene_file(opt.scene);
  apply_resolution(opt, spec);
  render::GroupingAccuracyOptions options;
  options.platform = *render::parse_platform(opt.platform);
  options.frame = opt.frame;
  options.timed_frames = std::max(opt.frames, 1);
  const std::vector<render::GroupingAccuracy> results =
      render::measure_grouping_accuracy(spec, subsystem, opt.variants, options);
  const std::string reference = std::string(scene::levels(subsystem).back());
  if (opt.json) {
    nlohmann::json rows = nlohmann::json::array();
    for (const render::GroupingAccuracy& a : results) {
      rows.push_back({{"variant", opt.subsystem + "." + a.variant},
                      {"reference", a.reference},
                      // JSON has no infinity: identical images (the reference) give null.
                      {"psnr_db", std::isfinite(a.psnr_db) ? nlohmann::json(a.psnr_db)
                                                           : nlohmann::json(nullptr)},
                      {"ssim", a.ssim},
                      {"frame_ms", a.frame_ms.median},
                      {"frame_ms_mad", a.frame_ms.mad},
                      {"fps", a.fps}});
    }
    const nlohmann::json out = {{"scene", opt.scene},
                                {"subsystem", opt.subsystem},
                                {"platform", opt.platform},
                                {"resolution", {spec.width, spec.height}},
                                {"lights", spec.lights()},
                                {"frame", opt.frame},
                                {"timed_frames", options.timed_frames},
                                {"reference", opt.subsystem + "." + reference},
                                {"groupings", rows}};
    std::cout << out.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << opt.scene << ": " << spec.width << "x" << spec.height << ", " << spec.lights()
            << " light(s), frame " << opt.frame << ", " << opt.platform << "; " << opt.subsystem
            << " groupings against " << opt.subsystem << "." << reference << "\n";
  std::cout << "  grouping       PSNR dB     SSIM   frame ms      FPS\n";
  for (const render::GroupingAccuracy& a : results) {
    char line[160];
    char psnr_text[32];
    if (std::isfinite(a.psnr_db)) {
      std::snprintf(psnr_text, sizeof psnr_text, "%8.2f", a.psnr_db);
    } else {
      std::snprintf(psnr_text, sizeof psnr_text, "%8s", "inf");
    }
    std::snprintf(line, sizeof line, "  %-12s %s  %7.4f  %9.3f  %7.1f\n", a.variant.c_str(), psnr_text,
                  a.ssim, a.frame_ms.median, a.fps);
    std::cout << line;
  }
  return kExitOk;
}

int run_accuracy(const AccuracyCommandOptions& opt) {
  // Physics and particles are measured by their own half (cli/accuracy_sim.h).
  if (opt.subsystem == "physics" || opt.subsystem == "particles") {
    return run_sim_accuracy(opt.subsystem, opt.json);
  }
  if (opt.subsystem == "shading" || opt.subsystem == "illumination" ||
      opt.subsystem == "reflection" || opt.subsystem == "post") {
    return run_grouping_accuracy(opt, *scene::parse_subsystem(opt.subsystem));
  }
  if (opt.subsystem != "shadows") {
    throw std::invalid_argument("--subsystem " + opt.subsystem +
                                ": expected shadows, shading, illumination, reflection, post, "
                                "physics or particles");
  }
  if (opt.scene.empty()) throw std::invalid_argument("--subsystem shadows needs --scene");
  scene::SceneSpec spec = scene::load_scene_file(opt.scene);
  apply_resolution(opt, spec);
  std::vector<std::string> variants = opt.variants;
  if (variants.empty()) {
    for (std::string_view v : render::implemented_shadow_variants()) variants.emplace_back(v);
  }
  render::AccuracyOptions options;
  options.platform = *render::parse_platform(opt.platform);
  options.frame = opt.frame;
  options.timed_frames = opt.frames;
  options.check_errors = false;
  std::vector<render::ShadowAccuracy> results;
  for (const std::string& v : variants)
    results.push_back(render::measure_shadow_accuracy(spec, v, options));

  if (opt.json) {
    nlohmann::json rows = nlohmann::json::array();
    for (const render::ShadowAccuracy& a : results) {
      nlohmann::json lights = nlohmann::json::array();
      for (const render::LightAccuracy& l : a.lights) {
        lights.push_back({{"pixels", l.pixels},
                          {"mismatched", l.mismatched},
                          {"false_lit", l.false_lit},
                          {"false_shadowed", l.false_shadowed},
                          {"reference_shadowed", l.reference_shadowed},
                          {"mismatch_share", l.mismatch_share()}});
      }
      rows.push_back({{"variant", "shadows." + a.variant},
                      {"mismatch_share", a.mismatch_share},
                      {"max_light_share", a.max_light_share},
                      {"frame_ms", a.frame_ms},
                      {"fps", a.fps},
                      {"lights", lights}});
    }
    const nlohmann::json out = {
        {"scene", opt.scene},
        {"subsystem", "shadows"},
        {"platform", opt.platform},
        {"resolution", {spec.width, spec.height}},
        {"frame", opt.frame},
        {"timed_frames", opt.frames},
        {"reference", "CPU ray cast (BVH over the casters) from the depth buffer's positions"},
        {"algorithms", rows}};
    std::cout << out.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << opt.scene << ": " << spec.width << "x" << spec.height << ", " << spec.lights()
            << " light(s), frame " << opt.frame << ", " << opt.platform
            << "; mismatches against the CPU ray-cast reference\n";
  std::cout << "  variant        mismatched   worst light   frame ms      FPS\n";
  for (const render::ShadowAccuracy& a : results) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-13s %9.4f%%  %10.4f%%  %9.3f  %7.1f\n", a.variant.c_str(),
                  100.0 * a.mismatch_share, 100.0 * a.max_light_share, a.frame_ms, a.fps);
    std::cout << line;
  }
  return kExitOk;
}

}  // namespace

void add_accuracy_command(CLI::App& app, Action& action) {
  auto opt = std::make_shared<AccuracyCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "accuracy",
      "Measure each shadow algorithm against a CPU ray-cast reference (share of pixels "
      "misclassified, lit vs shadowed), each quality grouping against its subsystem's highest "
      "(PSNR, SSIM), or the physics and particle levels, beside the frame time");
  cmd->add_option("--scene", opt->scene,
                  "Scene spec JSON file (shadows; physics and particles use their reference "
                  "scenes, sim/accuracy.h)");
  cmd->add_option("--subsystem", opt->subsystem,
                  "Subsystem to measure: shadows (default), shading, illumination, reflection, "
                  "post (quality groupings: PSNR and SSIM against the highest), physics or "
                  "particles");
  cmd->add_option("--variants", opt->variants,
                  "Variants, comma separated (default: every shadow algorithm this build "
                  "renders, or every grouping of the subsystem)")
      ->delimiter(',');
  cmd->add_option("--resolution", opt->resolution, "Override the spec's resolution, WxH");
  cmd->add_option("--frame", opt->frame, "Frame measured (default 2)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--frames", opt->frames, "Frames timed for the frame time (default 5)")
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--platform", opt->platform, "GL platform: osmesa (default) or egl")
      ->check(CLI::IsMember({"osmesa", "egl"}));
  cmd->add_flag("--json", opt->json, "Print one JSON document on stdout");
  cmd->callback([opt, &action] { action = [opt] { return run_accuracy(*opt); }; });
}

}  // namespace frameplan::cli
