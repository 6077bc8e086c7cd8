// frameplan accuracy --scene S [--subsystem shadows|shading|illumination|reflection|post|
//                                physics|particles] [--variants a,b,...]
// [--frame N]
//                    [--frames N] [--resolution WxH] [--platform osmesa|egl]
//                    [--diff-png DIR] [--map-sizes a,b,...] [--no-map-fitting] [--json]
// Per shadow algorithm and light, against the CPU ray-cast reference
// (render/shadows/accuracy.h): the share of the true shadow found (recall), the share of
// the drawn shadow that is real (precision), their IoU, the image-wide share of pixels
// misclassified beside them, and the frame time, so accuracy can be plotted against time
// (CLAIMS.md SH, C3-C6). --diff-png writes, per algorithm and light, the frame dimmed with
// its false-lit and false-shadowed pixels painted over it. --subsystem physics
// or particles hands over to cli/accuracy_sim.h. --subsystem shading, illumination,
// reflection or post: per quality grouping, PSNR and SSIM against the subsystem's highest
// grouping beside the median frame time (render/shading/grouping_accuracy.h).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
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
#include "frameplan/render/image.h"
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
  std::string diff_png;
  std::vector<int> map_sizes;
  bool no_fit = false;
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

nlohmann::json confusion_json(const render::ShadowConfusion& c) {
  return {{"counted", c.counted()},
          {"reference_shadowed", c.reference_shadowed()},
          {"drawn_shadowed", c.drawn_shadowed()},
          {"true_shadowed", c.true_shadowed},
          {"false_lit", c.false_lit},
          {"false_shadowed", c.false_shadowed},
          {"recall", c.recall()},
          {"precision", c.precision()},
          {"iou", c.iou()}};
}

int run_accuracy(const AccuracyCommandOptions& opt) {
  if (opt.subsystem != "shadows") {
    for (const auto& [flag, given] : {std::pair<const char*, bool>{"--diff-png", !opt.diff_png.empty()},
                                      {"--map-sizes", !opt.map_sizes.empty()},
                                      {"--no-map-fitting", opt.no_fit}}) {
      if (given) {
        throw std::invalid_argument(std::string(flag) + " is for --subsystem shadows, not " +
                                    opt.subsystem);
      }
    }
  }
  if (!opt.diff_png.empty() && std::filesystem::exists(opt.diff_png) &&
      !std::filesystem::is_directory(opt.diff_png)) {
    throw std::invalid_argument("--diff-png " + opt.diff_png + ": exists and is not a folder");
  }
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
  // The spec's shadow_map_size is one --map-sizes size; the flag, given, replaces it.
  std::vector<int> map_sizes = opt.map_sizes;
  if (map_sizes.empty() && spec.shadow_map_size) map_sizes = {*spec.shadow_map_size};
  spec.shadow_map_size.reset();
  std::vector<std::string> variants = opt.variants;
  if (variants.empty()) {
    for (std::string_view v : render::implemented_shadow_variants()) variants.emplace_back(v);
  }
  render::AccuracyOptions options;
  options.platform = *render::parse_platform(opt.platform);
  options.frame = opt.frame;
  options.timed_frames = opt.frames;
  options.check_errors = false;
  options.keep_images = !opt.diff_png.empty();
  options.settings.fit_maps = !opt.no_fit;
  // Each map-based variant once per --map-sizes size (a size outside its range is named
  // and skipped), every other variant once at its defaults.
  std::vector<render::ShadowAccuracy> results;
  std::vector<int> sizes;  // per result: the map size measured at, 0 for the default
  std::vector<std::string> skipped;
  for (const std::string& v : variants) {
    if (map_sizes.empty() || !render::has_map_size(v)) {
      results.push_back(render::measure_shadow_accuracy(spec, v, options));
      sizes.push_back(0);
      continue;
    }
    for (int size : map_sizes) {
      render::AccuracyOptions sized = options;
      render::set_map_size(v, size, sized.settings);
      if (const std::string why = sized.settings.validate(); why != "ok") {
        skipped.push_back(v + " at " + std::to_string(size) + ": " + why);
        continue;
      }
      results.push_back(render::measure_shadow_accuracy(spec, v, sized));
      sizes.push_back(size);
    }
  }
  for (const std::string& s : skipped) std::cerr << "frameplan: accuracy: skipped " << s << "\n";
  // Written once every algorithm is measured: a failed measurement leaves no images.
  std::vector<std::string> written;
  if (options.keep_images) {
    std::error_code ec;
    std::filesystem::create_directories(opt.diff_png, ec);
    if (ec) {
      throw std::runtime_error("--diff-png " + opt.diff_png + ": cannot make the folder (" +
                               ec.message() + ")");
    }
  }
  for (std::size_t r = 0; r < results.size() && options.keep_images; ++r) {
    const render::ShadowAccuracy& a = results[r];
    const std::string stem = a.variant + (sizes[r] > 0 ? "_map" + std::to_string(sizes[r]) : "");
    for (std::size_t l = 0; l < a.lights.size(); ++l) {
      const std::string path =
          (std::filesystem::path(opt.diff_png) / (stem + "_light" + std::to_string(l) + ".png"))
              .string();
      render::write_png(render::shadow_diff_image(a, l), path);
      written.push_back(path);
    }
  }

  if (opt.json) {
    nlohmann::json rows = nlohmann::json::array();
    for (std::size_t r = 0; r < results.size(); ++r) {
      const render::ShadowAccuracy& a = results[r];
      nlohmann::json lights = nlohmann::json::array();
      for (const render::LightAccuracy& l : a.lights) {
        lights.push_back({{"shadow", confusion_json(l.shadow)},
                          {"image", {{"pixels", l.pixels},
                                     {"mismatched", l.mismatched},
                                     {"false_lit", l.false_lit},
                                     {"false_shadowed", l.false_shadowed},
                                     {"reference_shadowed", l.reference_shadowed},
                                     {"mismatch_share", l.mismatch_share()}}}});
      }
      rows.push_back({{"variant", "shadows." + a.variant},
                      {"map_size", sizes[r]},
                      {"shadow", confusion_json(a.shadow)},
                      {"min_light_iou", a.min_light_iou()},
                      {"min_light_recall", a.min_light_recall()},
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
        {"reference", "CPU ray cast (BVH over the casters) from each pixel's interpolated position"},
        {"counted", "pixels facing the light whose unshadowed contribution reaches half an "
                    "8-bit step"},
        {"diff_png", written},
        {"fit_maps", !opt.no_fit},
        {"skipped", skipped},
        {"algorithms", rows}};
    std::cout << out.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << opt.scene << ": " << spec.width << "x" << spec.height << ", " << spec.lights()
            << " light(s), frame " << opt.frame << ", " << opt.platform
            << "; each light's shadow against the CPU ray-cast reference\n"
            << "  (recall: share of the true shadow found; precision: share of the drawn shadow "
               "that is real;\n   IoU of the two, all lights pooled and the worst light; "
               "image: share of all pixels misclassified)\n";
  std::cout << "  variant        map  recall  precision     IoU  worst IoU     image   frame ms      FPS\n";
  for (std::size_t r = 0; r < results.size(); ++r) {
    const render::ShadowAccuracy& a = results[r];
    char line[220];
    const std::string map = sizes[r] > 0 ? std::to_string(sizes[r]) : "-";
    std::snprintf(line, sizeof line, "  %-12s %5s %7.4f  %9.4f  %6.4f  %9.4f  %7.3f%%  %9.3f  %7.1f\n",
                  a.variant.c_str(), map.c_str(), a.shadow.recall(), a.shadow.precision(),
                  a.shadow.iou(), a.min_light_iou(), 100.0 * a.mismatch_share, a.frame_ms, a.fps);
    std::cout << line;
  }
  for (const std::string& path : written) std::cout << "wrote " << path << "\n";
  return kExitOk;
}

}  // namespace

void add_accuracy_command(CLI::App& app, Action& action) {
  auto opt = std::make_shared<AccuracyCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "accuracy",
      "Measure each shadow algorithm's shadow against a CPU ray-cast reference (recall, "
      "precision and IoU per light, the image-wide share misclassified beside them), each "
      "quality grouping against its subsystem's highest "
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
  cmd->add_option("--diff-png", opt->diff_png,
                  "Shadows: write DIR/<variant>_light<N>.png per algorithm and light, the frame "
                  "dimmed with false-lit pixels red and false-shadowed cyan (uncounted pixels "
                  "darker still)");
  cmd->add_option("--map-sizes", opt->map_sizes,
                  "Shadows: measure each map-based algorithm at these map (or table) edges in "
                  "texels, comma separated: shadow_map and chan_durand 16-4096, mccool's depth "
                  "maps 16-256, thakur's table 16-1024 (powers of two; others are skipped and "
                  "named)")
      ->delimiter(',')
      ->check(CLI::Range(1, 65536));
  cmd->add_flag("--no-map-fitting", opt->no_fit,
                "Shadows: render the maps as whole cubes, not fitted to the casters (what the "
                "fitting buys: render/shadows/settings.h fit_maps)");
  cmd->add_flag("--json", opt->json, "Print one JSON document on stdout");
  cmd->callback([opt, &action] { action = [opt] { return run_accuracy(*opt); }; });
}

}  // namespace frameplan::cli
