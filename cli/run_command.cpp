// frameplan run --scene S [--frames N] [--warmup N] [--platform osmesa|egl] [--png F]
//               [--no-pass-times] [--check-gl] [--json]
// Renders a scene spec headless (render/run.h) and prints the median and MAD frame time,
// FPS, per-pass times and work counters; --png writes the last frame. The physics and
// particles the spec names are stepped and drawn each frame (render/scene_simulation.h),
// their times beside the passes'.
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "command.h"
#include "frameplan/measure/counters_json.h"
#include "frameplan/measure/heap.h"
#include "llvmpipe_env.h"
#include "frameplan/render/image.h"
#include "frameplan/render/platform.h"
#include "frameplan/render/run.h"
#include "frameplan/render/scene_simulation.h"
#include "frameplan/validate/live.h"
#include "frameplan/model/composition.h"
#include "default_models.h"
#include "live_json.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::cli {
namespace {

struct RunCommandOptions {
  std::string scene;
  int frames = 60;
  int warmup = 5;
  std::string platform = "osmesa";
  std::string png;
  bool json = false;
  bool no_pass_times = false;
  bool check_gl = false;
  std::string heap = measure::kHeapResident;
  // The live engine (validate/live.h): with `auto` subsystems, or every named one with
  // --adaptive.
  bool adaptive = false;
  std::string kb_dir = FRAMEPLAN_DATA_DIR "/knowledge";
  std::string models;  // "": the file fitted on this machine (default_models.h)
  int evaluate_every = 10;
  std::string trace;
  bool explain = false;
};

nlohmann::json statistic_json(const render::Statistic& s) {
  return {{"median", s.median}, {"mad", s.mad}};
}

nlohmann::json counters_json(const render::FrameCounters& c) {
  nlohmann::json j = measure::counters_json(c);
  j["shadow_draw_calls"] = c.shadow_draw_calls;
  return j;
}

nlohmann::json groupings_json(const render::GroupingCounters& g) {
  return {{"programs", g.programs},
          {"textures", g.textures},
          {"cube_maps_allocated", g.cube_maps_allocated},
          {"post_targets_allocated", g.post_targets_allocated},
          {"hdr_targets_allocated", g.hdr_targets_allocated},
          {"render_target_bytes", g.render_target_bytes},
          {"passes", g.passes},
          {"lights_shaded", g.lights_shaded},
          {"cube_faces_rendered_gpu", g.cube_faces_rendered_gpu},
          {"cube_faces_uploaded", g.cube_faces_uploaded}};
}

// The spec's simulations as run: what was stepped and drawn, and what it cost.
nlohmann::json simulation_json(const render::RunSummary& s) {
  nlohmann::json out = nlohmann::json::object();
  if (!s.physics_variant.empty()) {
    out["physics"] = {{"variant", s.physics_variant},
                      {"step_ms", statistic_json(s.physics_ms)},
                      {"bodies", s.last_step.bodies},
                      {"contacts", s.last_step.contacts},
                      {"shadow_rebuild_ms", statistic_json(s.shadow_rebuild_ms)}};
  }
  if (!s.particles_variant.empty()) {
    out["particles"] = {{"variant", s.particles_variant},
                        {"update_ms", statistic_json(s.particles_ms)},
                        {"draw_ms", statistic_json(s.particles_draw_ms)},
                        {"live", s.last_step.particles_live},
                        {"updated", s.last_step.particles_updated},
                        {"drawn", s.particles_drawn}};
  }
  if (!s.simulation_note.empty()) out["note"] = s.simulation_note;
  return out;
}

// The live run: its summary, and with `frames` every frame.
nlohmann::json live_json(const validate::LiveRun& r, bool frames) {
  nlohmann::json why = nlohmann::json::object();
  for (const validate::SubsystemDecision& sd : r.last_decision.subsystems) {
    if (sd.fixed) continue;
    nlohmann::json facts = nlohmann::json::object();
    for (const auto& [name, f] : sd.facts) facts[name] = {{"value", f.value}, {"source", f.source}, {"detail", f.detail}};
    why[sd.subsystem] = {{"rules_pick", sd.selection.variant}, {"crisp", sd.selection.crisp}, {"facts", facts}};
  }
  const char* threads = std::getenv("LP_NUM_THREADS");
  nlohmann::json out = {{"live", true},
                        {"lp_num_threads", threads != nullptr ? nlohmann::json(threads) : nlohmann::json(nullptr)},
                        {"heap", measure::heap_policy()},
                        {"frames", r.frames.size()},
                        {"evaluations", r.evaluations},
                        {"budget_ms", r.budget_ms},
                        {"median_frame_ms", r.median_frame_ms},
                        {"over_budget", r.over_budget},
                        {"oscillations", r.oscillations},
                        {"held_back", r.held_back},
                        {"held_fitting", r.held_fitting},
                        {"mean_settle_frames", r.mean_settle_frames},
                        {"selection", r.final_selection},
                        {"switches", live_switches_json(r.switches)},
                        {"why", why},
                        {"models", r.models_note}};
  if (frames) {
    nlohmann::json rows = nlohmann::json::array();
    for (const validate::LiveFrame& f : r.frames) {
      nlohmann::json row = {{"frame", f.frame},         {"frame_ms", f.frame_ms}, {"physics_ms", f.physics_ms},
                            {"particles_ms", f.particles_ms}, {"cpu_ms", f.cpu_ms}, {"stall_ms", f.stall_ms},
                            {"selection", f.selection}, {"evaluated", f.evaluated}};
      if (!f.facts.empty()) row["facts"] = f.facts;
      rows.push_back(std::move(row));
    }
    out["per_frame"] = rows;
  }
  return out;
}

// Writes beside the target and renames, so a failed write leaves nothing half-written.
void write_png_atomically(const render::Image& image, const std::string& path) {
  const std::string partial = path + ".partial";
  try {
    render::write_png(image, partial);
    std::filesystem::rename(partial, path);
  } catch (const std::exception& e) {
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    throw std::runtime_error(path + ": cannot write the PNG file (" + e.what() + ")");
  }
}

std::string ms(double value) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << value << " ms";
  return out.str();
}

// Writes the trace (.csv: one row per frame; else JSON), beside the target and renamed.
void write_trace(const validate::LiveRun& r, const std::string& path) {
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial);
    if (std::filesystem::path(path).extension() == ".csv") {
      std::vector<std::string> subsystems, facts;
      for (const auto& [k, v] : r.final_selection) subsystems.push_back(k);
      std::set<std::string> fact_names;
      for (const validate::LiveFrame& f : r.frames) {
        for (const auto& [k, v] : f.facts) fact_names.insert(k);
      }
      facts.assign(fact_names.begin(), fact_names.end());
      out << "frame,frame_ms,physics_ms,particles_ms,cpu_ms,stall_ms,evaluated";
      for (const std::string& k : subsystems) out << "," << k;
      for (const std::string& k : facts) out << "," << k;
      out << "\n";
      for (const validate::LiveFrame& f : r.frames) {
        out << f.frame << "," << f.frame_ms << "," << f.physics_ms << "," << f.particles_ms << "," << f.cpu_ms << ","
            << f.stall_ms << "," << (f.evaluated ? 1 : 0);
        for (const std::string& k : subsystems) out << "," << (f.selection.count(k) ? f.selection.at(k) : "");
        for (const std::string& k : facts) {
          out << ",";
          if (auto it = f.facts.find(k); it != f.facts.end()) out << it->second;
        }
        out << "\n";
      }
    } else {
      out << live_json(r, true).dump(1) << "\n";
    }
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(partial, ignored);
      throw std::runtime_error(path + ": cannot write the trace");
    }
  }
  std::filesystem::rename(partial, path);
}

int run_live_engine(const RunCommandOptions& opt, scene::SceneSpec spec) {
  apply_heap_option(opt.heap);
  if (opt.adaptive) {
    for (auto& [sub, choice] : spec.effects) choice = scene::EffectChoice{true, ""};
  }
  validate::LiveOptions o;
  o.kb_dir = opt.kb_dir;
  o.platform = *render::parse_platform(opt.platform);
  o.frames = opt.frames;
  o.evaluate_every = opt.evaluate_every;
  o.explain = opt.explain;
  model::ModelsFile models;
  o.models_file = models_file_or_default(opt.models, std::cerr);
  try {
    models = model::read_models_file(o.models_file);
    o.models = &models;
  } catch (const std::invalid_argument& e) {
    if (!opt.models.empty()) throw;  // a file the user named must be readable
    std::cerr << "frameplan run: models not used (" << e.what() << ")\n";
  }
  o.keep_image = !opt.png.empty();
  const validate::LiveRun r = validate::run_live(spec, o);
  if (!opt.trace.empty()) write_trace(r, opt.trace);
  if (!opt.png.empty()) write_png_atomically(r.image, opt.png);
  if (opt.json) {
    std::cout << live_json(r, false).dump(2) << "\n";
    return kExitOk;
  }
  std::cout << opt.scene << ": the live engine, " << r.frames.size() << " frames, the selector every "
            << opt.evaluate_every << " frames (" << r.evaluations << " evaluations; " << r.models_note << ")\n";
  for (const auto& [sub, v] : r.final_selection) std::cout << "  " << sub << ": " << v << "\n";
  std::cout << "  frame      median " << ms(r.median_frame_ms) << " against the " << ms(r.budget_ms) << " budget; "
            << r.over_budget << " frames over it\n"
            << "  switches   " << r.switches.size() << ", " << r.oscillations << " oscillations, " << r.held_back
            << " returns to a variant measured over the budget held off, " << r.held_fitting
            << " switches from a frame within the budget to one expected over it held off, settled in "
            << std::fixed << std::setprecision(0) << r.mean_settle_frames << " frames on average\n";
  for (const validate::LiveSwitch& w : r.switches) {
    std::cout << "    frame " << w.frame << ": " << w.subsystem << " " << w.from << " -> " << w.to << ", stall "
              << ms(w.stall_ms) << " (" << w.what << ")\n";
  }
  for (const validate::SubsystemDecision& sd : r.last_decision.subsystems) {
    if (sd.fixed) continue;
    std::cout << "  why " << sd.subsystem << ": the rules pick " << (sd.selection.variant.empty() ? "nothing" : sd.selection.variant)
              << " (crisp " << std::setprecision(3) << sd.selection.crisp << ") at the last evaluation's facts:";
    for (const auto& [name, f] : sd.facts) std::cout << " " << name << "=" << std::setprecision(3) << f.value;
    std::cout << "\n";
    if (opt.explain) std::cout << sd.selection.explanation.to_text();
  }
  if (!opt.trace.empty()) std::cout << "  trace      " << opt.trace << "\n";
  if (!opt.png.empty()) std::cout << "  png        " << opt.png << "\n";
  return kExitOk;
}

int run_render(const RunCommandOptions& opt) {
  const scene::SceneSpec spec = scene::load_scene_file(opt.scene);
  bool any_auto = false;
  for (const auto& [sub, choice] : spec.effects) any_auto = any_auto || choice.automatic;
  if (any_auto || opt.adaptive) return run_live_engine(opt, spec);
  apply_heap_option(opt.heap);
  render::RunOptions options;
  options.platform = *render::parse_platform(opt.platform);  // CLI11 checked the name
  options.frames = opt.frames;
  options.warmup = opt.warmup;
  options.time_passes = !opt.no_pass_times;
  options.check_errors = opt.check_gl;
  options.keep_image = !opt.png.empty();
  options.simulation = render::make_scene_simulation;
  const render::RunSummary s = render::run_scene(spec, options);
  if (!opt.png.empty()) write_png_atomically(s.image, opt.png);
  const char* threads = std::getenv("LP_NUM_THREADS");

  if (opt.json) {
    nlohmann::json out = {
        {"scene", opt.scene},
        {"platform", s.platform},
        {"gl_renderer", s.gl_renderer},
        {"gl_version", s.gl_version},
        {"lp_num_threads", threads != nullptr ? nlohmann::json(threads) : nlohmann::json(nullptr)},
        {"heap", measure::heap_policy()},  // as the rows record it: "" or "resident"
        {"resolution", {s.width, s.height}},
        {"mesh", s.mesh},
        {"mesh_triangles", s.mesh_triangles},
        {"objects", s.objects},
        {"lights", s.lights},
        {"shadow_technique", s.shadow_technique},
        {"shadow_note",
         s.shadow_note.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.shadow_note)},
        {"frames", s.frames},
        {"warmup", s.warmup},
        {"pass_timing", s.time_passes},
        {"frame_ms", statistic_json(s.frame_ms)},
        {"fps", s.fps},
        {"passes",
         {{"ambient_ms", statistic_json(s.ambient_ms)},
          {"shadow_ms", statistic_json(s.shadow_ms)},
          {"lighting_ms", statistic_json(s.lighting_ms)},
          {"reflection_ms", statistic_json(s.reflection_ms)},
          {"post_ms", statistic_json(s.post_ms)}}},
        {"counters", counters_json(s.counters)},
        {"simulation", simulation_json(s)},
        {"groupings", groupings_json(s.groupings)},
        {"frame_times_ms", s.frame_times_ms},
        {"png", opt.png.empty() ? nlohmann::json(nullptr) : nlohmann::json(opt.png)}};
    std::cout << out.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << opt.scene << ": " << s.width << "x" << s.height << ", " << s.mesh << " ("
            << s.mesh_triangles << " triangles) x " << s.objects << ", " << s.lights
            << " light(s), shadows: " << s.shadow_technique << "\n"
            << "  platform   " << s.platform << " (" << s.gl_renderer << ", " << s.gl_version
            << ", LP_NUM_THREADS=" << (threads != nullptr ? threads : "unset") << ", heap "
            << (measure::heap_policy().empty() ? "default" : measure::heap_policy()) << ")\n"
            << "  frames     " << s.frames << " timed after " << s.warmup << " warm-up\n"
            << "  frame      median " << ms(s.frame_ms.median) << ", MAD " << ms(s.frame_ms.mad)
            << ", " << std::fixed << std::setprecision(1) << s.fps << " FPS\n";
  if (s.time_passes) {
    std::cout << "  ambient    median " << ms(s.ambient_ms.median) << ", MAD "
              << ms(s.ambient_ms.mad) << "\n"
              << "  shadow     median " << ms(s.shadow_ms.median) << ", MAD " << ms(s.shadow_ms.mad)
              << "\n"
              << "  lighting   median " << ms(s.lighting_ms.median) << ", MAD "
              << ms(s.lighting_ms.mad) << "\n";
    if (s.reflection_ms.median > 0) {
      std::cout << "  reflection median " << ms(s.reflection_ms.median) << ", MAD " << ms(s.reflection_ms.mad) << "\n";
    }
    if (s.post_ms.median > 0) {
      std::cout << "  post       median " << ms(s.post_ms.median) << ", MAD " << ms(s.post_ms.mad) << "\n";
    }
  }
  const render::FrameCounters& c = s.counters;
  std::cout << "  counters   " << c.draw_calls << " draw calls, " << c.triangles << " triangles, "
            << c.fragments << " fragments (" << c.fragments_ambient << " ambient, "
            << c.fragments_lighting << " lighting)\n";
  if (!s.shadow_note.empty()) std::cout << "  shadows    " << s.shadow_note << "\n";
  if (!s.physics_variant.empty()) {
    std::cout << "  physics    " << s.physics_variant << ": " << s.last_step.bodies << " bodies stepped and drawn, "
              << s.last_step.contacts << " contacts; step median " << ms(s.physics_ms.median) << ", MAD "
              << ms(s.physics_ms.mad) << "\n";
    if (s.shadow_technique != "none") {
      std::cout << "  shadows    rebuilt over the moved casters each frame: median " << ms(s.shadow_rebuild_ms.median)
                << "\n";
    }
  }
  if (!s.particles_variant.empty()) {
    std::cout << "  particles  " << s.particles_variant << ": " << s.last_step.particles_live << " live, "
              << s.particles_drawn << " drawn; update median " << ms(s.particles_ms.median) << ", draw median "
              << ms(s.particles_draw_ms.median) << "\n";
  }
  if (!s.simulation_note.empty()) std::cout << "  simulation " << s.simulation_note << "\n";
  const render::GroupingCounters& g = s.groupings;
  if (g.programs > 0 || g.passes > 0) {
    std::cout << "  groupings  " << g.passes << " passes, " << g.lights_shaded << " lights shaded, "
              << g.cube_maps_allocated << " cube maps (" << g.cube_faces_rendered_gpu << " faces on the GPU, "
              << g.cube_faces_uploaded << " from the CPU), " << g.post_targets_allocated << " post targets, "
              << g.render_target_bytes / 1024 << " KiB of targets\n";
  }
  if (c.silhouette_edges > 0 || c.shadow_volume_triangles > 0 || c.shadow_draw_calls > 0) {
    std::cout << "  shadow     " << c.shadow_draw_calls << " draw calls, " << c.silhouette_edges
              << " silhouette edges, " << c.shadow_volume_triangles << " volume triangles\n";
  }
  if (!opt.png.empty()) std::cout << "  png        " << opt.png << "\n";
  return kExitOk;
}

}  // namespace

void add_run_command(CLI::App& app, Action& action) {
  auto opt = std::make_shared<RunCommandOptions>();
  CLI::App* run = app.add_subcommand(
      "run",
      "Render a scene headless (OpenGL 4.5 via OSMesa or EGL) and print its frame time, "
      "per-pass times and work counters");
  run->add_option("--scene", opt->scene, "Scene spec JSON file")->required();
  run->add_option("--frames", opt->frames, "Timed frames (default 60)")
      ->check(CLI::Range(1, 1000000));
  run->add_option("--warmup", opt->warmup, "Warm-up frames, rendered and dropped (default 5)")
      ->check(CLI::Range(0, 1000000));
  run->add_option("--platform", opt->platform, "GL platform: osmesa (default) or egl")
      ->check(CLI::IsMember({"osmesa", "egl"}));
  run->add_option("--png", opt->png, "Write the last frame as a PNG file");
  run->add_flag("--no-pass-times", opt->no_pass_times,
                "Time whole frames only (no glFinish between passes)");
  run->add_flag("--check-gl", opt->check_gl, "Check for GL errors after every pass");
  add_heap_option(*run, opt->heap);
  run->add_flag("--adaptive", opt->adaptive,
                "Let the live engine select every subsystem the spec names (as if each were auto)");
  run->add_option("--kb", opt->kb_dir, "Knowledge bases for the live engine")->capture_default_str();
  run->add_option("--models", opt->models,
                  "Models for the live engine's what-ifs (default: the one fitted on this machine)");
  run->add_option("--evaluate-every", opt->evaluate_every, "Frames between the live engine's evaluations")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  run->add_option("--trace", opt->trace, "Per-frame trace of the live engine (.csv, else JSON)");
  run->add_flag("--explain", opt->explain, "With the live engine: why each subsystem's last pick");
  run->add_flag("--json", opt->json, "Print one JSON document on stdout");
  run->callback([opt, &action] { action = [opt] { return run_render(*opt); }; });
}

}  // namespace frameplan::cli
