// frameplan accuracy --scene S [--subsystem shadows|physics|particles] [--variants a,b,...]
// [--frame N]
//                    [--frames N] [--resolution WxH] [--platform osmesa|egl] [--json]
// Per shadow algorithm: the share of pixels whose lit/shadowed state differs from the CPU
// ray-cast reference (render/shadows/accuracy.h), the worst light's share and the frame
// time, so accuracy can be plotted against time (CLAIMS.md SH, C3-C6). --subsystem physics
// or particles hands over to cli/accuracy_sim.h.
#include <CLI/CLI.hpp>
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

int run_accuracy(const AccuracyCommandOptions& opt) {
  // Physics and particles are measured by their own half (cli/accuracy_sim.h).
  if (opt.subsystem == "physics" || opt.subsystem == "particles") {
    return run_sim_accuracy(opt.subsystem, opt.json);
  }
  if (opt.subsystem != "shadows") {
    throw std::invalid_argument("--subsystem " + opt.subsystem +
                                ": expected shadows, physics or particles");
  }
  if (opt.scene.empty()) throw std::invalid_argument("--subsystem shadows needs --scene");
  scene::SceneSpec spec = scene::load_scene_file(opt.scene);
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
      "Measure each shadow algorithm against a CPU ray-cast reference: share of pixels "
      "misclassified (lit vs shadowed) and frame time");
  cmd->add_option("--scene", opt->scene,
                  "Scene spec JSON file (shadows; physics and particles use their reference "
                  "scenes, sim/accuracy.h)");
  cmd->add_option("--subsystem", opt->subsystem,
                  "Subsystem to measure: shadows (default), physics or particles");
  cmd->add_option("--variants", opt->variants,
                  "Shadow variants, comma separated (default: every one this build renders)")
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
