// frameplan scene check FILE...: validates scene specs and prints the features they imply.
// frameplan scene layout FILE: where the layout puts the camera and lights, and each light's
// shadow-volume and cube-map estimates.
#include <CLI/CLI.hpp>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "command.h"
#include "frameplan/scene/features.h"
#include "frameplan/scene/layout.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::cli {
namespace {

nlohmann::json features_json(const scene::Features& f) {
  nlohmann::json active = nlohmann::json::object();
  for (const scene::ActiveSubsystem& a : f.active) {
    active[std::string(scene::subsystem_name(a.subsystem))] =
        a.choice.automatic ? "auto" : a.choice.variant;
  }
  return {{"static_lights", f.static_lights},
          {"dynamic_lights", f.dynamic_lights},
          {"lights", f.lights},
          {"polygons_per_object", f.polygons_per_object},
          {"objects", f.objects},
          {"visible_objects", f.visible_objects},
          {"object_pixels", f.object_pixels},
          {"volume_pixels", f.volume_pixels},
          {"volume_span_px", f.volume_span_px},
          {"cube_faces", f.cube_faces},
          {"cube_texels", f.cube_texels},
          {"polygons", f.polygons},
          {"particles", f.particles},
          {"pixels", f.pixels},
          {"caster_distance", f.caster_distance},
          {"budget_fps", f.budget_fps},
          {"budget_ms", f.budget_ms},
          {"subsystems", active}};
}

std::string fixed(double v, int decimals) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << v;
  return s.str();
}

void print_text(const std::string& file, const scene::Features& f) {
  std::cout << file << ": ok\n"
            << "  lights           " << f.lights << " (" << f.static_lights << " static, "
            << f.dynamic_lights << " dynamic)\n"
            << "  polygons         " << f.polygons << " (" << f.objects << " objects x "
            << f.polygons_per_object << ")\n"
            << "  in view          " << fixed(f.visible_objects, 1) << " objects covering "
            << fixed(f.object_pixels, 0) << " pixels\n";
  // Shadow volumes are estimated only when the spec calls for shadows (scene/layout.h).
  if (f.volume_pixels > 0 || f.volume_span_px > 0) {
    std::cout << "  shadow volumes   " << fixed(f.volume_pixels, 0)
              << " pixels filled, extrusions over " << fixed(f.volume_span_px, 0)
              << " pixels\n"
              << "  cube maps        casters reach " << fixed(f.cube_faces, 1)
              << " faces, cover " << fixed(f.cube_texels, 0) << " texels\n";
  }
  std::cout << "  particles        " << f.particles << "\n"
            << "  pixels           " << f.pixels << "\n"
            << "  caster_distance  " << f.caster_distance << "\n"
            << "  budget           " << f.budget_fps << " FPS (" << f.budget_ms << " ms)\n"
            << "  subsystems      ";
  if (f.active.empty()) std::cout << " (none)";
  for (const scene::ActiveSubsystem& a : f.active) {
    std::cout << " " << scene::subsystem_name(a.subsystem) << "="
              << (a.choice.automatic ? "auto" : a.choice.variant);
  }
  std::cout << "\n";
}

struct SceneCheckOptions {
  std::vector<std::string> files;
  bool json = false;
};

int run_scene_check(const SceneCheckOptions& opt) {
  nlohmann::json out = nlohmann::json::array();
  int status = kExitOk;
  for (const std::string& file : opt.files) {
    try {
      const scene::Features f = scene::features(scene::load_scene_file(file));
      if (opt.json) {
        out.push_back({{"file", file}, {"ok", true}, {"features", features_json(f)}});
      } else {
        print_text(file, f);
      }
    } catch (const scene::SpecError& e) {
      std::cerr << "frameplan: " << e.what() << "\n";
      if (opt.json) {
        out.push_back({{"file", file},
                       {"ok", false},
                       {"error", {{"path", e.json_path()}, {"expected", e.expected()}}}});
      }
      status = kExitBadInput;
    }
  }
  if (opt.json) std::cout << out.dump(2) << "\n";
  return status;
}

struct SceneLayoutOptions {
  std::string file;
  std::int64_t frame = 0;
  bool json = false;
};

nlohmann::json vec_json(const glm::vec3& v) { return {v.x, v.y, v.z}; }

std::string vec_text(const glm::vec3& v) {
  return "(" + fixed(v.x, 2) + ", " + fixed(v.y, 2) + ", " + fixed(v.z, 2) + ")";
}

// Where the scene layout puts the camera and the lights at a frame, and each light's
// shadow-volume and cube-map estimates (scene/layout.h), whether or not the spec calls for
// shadows.
int run_scene_layout(const SceneLayoutOptions& opt) {
  scene::SceneSpec spec;
  try {
    spec = scene::load_scene_file(opt.file);
  } catch (const scene::SpecError& e) {
    std::cerr << "frameplan: " << e.what() << "\n";
    return kExitBadInput;
  }
  const scene::SceneLayout layout(spec);
  const std::vector<scene::VolumeCoverage> coverage = scene::volume_coverage_per_light(spec);
  const scene::CameraPose camera = layout.camera(opt.frame);
  if (opt.json) {
    nlohmann::json lights = nlohmann::json::array();
    for (std::size_t i = 0; i < layout.light_paths().size(); ++i) {
      lights.push_back({{"index", i},
                        {"dynamic", layout.light_paths()[i].dynamic},
                        {"position", vec_json(layout.light_position(i, opt.frame))},
                        {"volume_fill", coverage[i].fill},
                        {"volume_span_px", coverage[i].span_px},
                        {"cube_faces", coverage[i].cube_faces},
                        {"cube_texels", coverage[i].cube_texels}});
    }
    std::cout << nlohmann::json{{"file", opt.file},
                                {"frame", opt.frame},
                                {"objects", layout.objects().size()},
                                {"object_radius", layout.object_radius()},
                                {"camera",
                                 {{"position", vec_json(camera.position)},
                                  {"target", vec_json(camera.target)},
                                  {"fov_deg", camera.fov_deg}}},
                                {"lights", lights}}
                     .dump(2)
              << "\n";
    return kExitOk;
  }
  std::cout << opt.file << ": " << layout.objects().size() << " objects (radius "
            << fixed(layout.object_radius(), 2) << "), frame " << opt.frame << "\n"
            << "  camera at " << vec_text(camera.position) << " looking at "
            << vec_text(camera.target) << "\n"
            << "  light  kind     position                    volume fill  volume span"
               "  cube faces  cube texels\n";
  for (std::size_t i = 0; i < layout.light_paths().size(); ++i) {
    std::cout << "  " << std::left << std::setw(6) << i << " " << std::setw(8)
              << (layout.light_paths()[i].dynamic ? "dynamic" : "static") << " " << std::setw(27)
              << vec_text(layout.light_position(i, opt.frame)) << " " << std::setw(12)
              << fixed(coverage[i].fill, 3) << " " << std::setw(11)
              << (fixed(coverage[i].span_px, 0) + " px") << "  " << std::setw(10)
              << fixed(coverage[i].cube_faces, 2) << "  " << fixed(coverage[i].cube_texels, 0)
              << "\n"
              << std::right;
  }
  return kExitOk;
}

}  // namespace

void add_scene_command(CLI::App& app, Action& action) {
  CLI::App* scene = app.add_subcommand("scene", "Scene specs: check them, see their features");
  scene->require_subcommand(1);
  auto opt = std::make_shared<SceneCheckOptions>();
  CLI::App* check =
      scene->add_subcommand("check",
                            "Validate scene spec files and print the features each implies "
                            "(exit 2 if any is invalid)");
  check->add_option("files", opt->files, "Scene spec JSON files")->required();
  check->add_flag("--json", opt->json, "Print one JSON document on stdout");
  check->callback([opt, &action] { action = [opt] { return run_scene_check(*opt); }; });

  auto lopt = std::make_shared<SceneLayoutOptions>();
  CLI::App* layout = scene->add_subcommand(
      "layout",
      "Print where the scene layout puts the camera and the lights at a frame, and each "
      "light's shadow-volume estimates (screens filled, extrusions' span in pixels) and "
      "cube-map estimates (faces the casters reach, texels their discs cover), averaged over "
      "the camera's swing, as the cost models read them");
  layout->add_option("file", lopt->file, "Scene spec JSON file")->required();
  layout->add_option("--frame", lopt->frame, "Frame for the positions (default 0)")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{1} << 40));
  layout->add_flag("--json", lopt->json, "Print one JSON document on stdout");
  layout->callback([lopt, &action] { action = [lopt] { return run_scene_layout(*lopt); }; });
}

}  // namespace frameplan::cli
