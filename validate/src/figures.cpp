#include "frameplan/validate/figures.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "frameplan/validate/live.h"

extern char** environ;

namespace frameplan::validate {
namespace {

namespace fs = std::filesystem;

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// A variant id without its subsystem: "shadows.chan_durand" -> "chan_durand".
std::string short_name(const std::string& variant) {
  const auto dot = variant.find('.');
  return dot == std::string::npos ? variant : variant.substr(dot + 1);
}

FigureSeries by_lights(const Measurements& m, const std::string& variant, LightKind kind, int lo,
                       int hi, const std::string& title) {
  FigureSeries s;
  s.title = title;
  for (int l : m.light_counts(variant, kind)) {
    if (l < lo || l > hi) continue;
    s.points.emplace_back(l, 1000.0 / *m.frame_ms(variant, l, kind));
  }
  return s;
}

// One FPS-against-lights figure over the measured variants of `variants`; listed as
// missing when none has a point in [lo, hi].
void add_lights_figure(const Measurements& m, FigureSet& out, FigureSpec f,
                       const std::vector<std::string>& variants, int lo, int hi) {
  for (const std::string& v : variants) {
    FigureSeries s = by_lights(m, v, LightKind::kDynamic, lo, hi, short_name(v));
    if (!s.points.empty()) f.series.push_back(std::move(s));
  }
  if (f.series.empty()) {
    out.missing.push_back({f.thesis, f.title, "not measured on this machine"});
    return;
  }
  f.xlabel = "lights";
  f.ylabel = "FPS";
  f.caption += " Measured median frame times of the reference scene (" +
               m.reference().describe() + "), as FPS.";
  out.figures.push_back(std::move(f));
}

void add_quantity_figure(const Measurements& m, FigureSet& out, FigureSpec f,
                         const std::vector<std::string>& variants, const std::string& quantity) {
  for (const std::string& v : variants) {
    FigureSeries s;
    s.title = short_name(v);
    for (const MeasuredPoint& p : m.by_quantity(v, quantity)) {
      s.points.emplace_back(quantity == "objects" ? p.objects : p.particles, p.fps());
    }
    if (!s.points.empty()) f.series.push_back(std::move(s));
  }
  if (f.series.empty()) {
    out.missing.push_back({f.thesis, f.title, "not measured on this machine"});
    return;
  }
  f.xlabel = quantity;
  f.ylabel = "FPS";
  out.figures.push_back(std::move(f));
}

std::vector<std::string> qualified(const std::string& subsystem,
                                   const std::vector<std::string>& levels) {
  std::vector<std::string> out;
  for (const std::string& l : levels) out.push_back(subsystem + "." + l);
  return out;
}

// The thesis's figures of each scenario's run (5.4).
std::string thesis_replay_figures(const std::string& id) {
  if (id == "X-SH-fwd") return "Figs 5.4, 5.5";
  if (id == "X-SH-rev") return "Figs 5.6, 5.7";
  if (id == "X-SQ") return "Figs 5.8, 5.9";
  if (id == "X-LI") return "Figs 5.10, 5.11";
  if (id == "X-RR") return "Figs 5.12, 5.13";
  if (id == "X-PH") return "Fig 5.14";
  if (id == "X-PA") return "Fig 5.15";
  if (id == "X-PP") return "Fig 5.16";
  return "Figs 5.4-5.16";
}

// A figure of scenario `id`'s run: its file (`prefix` + the id, '-' as '_') and the
// thesis's figures of that scenario.
FigureSpec scenario_figure(const std::string& prefix, const std::string& id) {
  FigureSpec f;
  f.file = prefix + id;
  for (char& c : f.file) {
    if (c == '-') c = '_';
  }
  f.thesis = thesis_replay_figures(id);
  return f;
}

const std::vector<std::string> kShadowVariants = {
    "shadows.depth_fail", "shadows.shadow_map", "shadows.mccool",
    "shadows.thakur",     "shadows.chan_durand", "shadows.octree_sse"};

std::string run_and_capture(const std::string& program, const std::string& script,
                            const std::string& err_path, int* status) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  std::vector<char*> argv = {const_cast<char*>(program.c_str()),
                             const_cast<char*>(script.c_str()), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    *status = -1;
    return program + ": cannot start";
  }
  int wstatus = 0;
  while (waitpid(pid, &wstatus, 0) < 0 && errno == EINTR) {
  }
  *status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
  std::ifstream in(err_path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

FigureSet thesis_figures(const Measurements& m) {
  FigureSet out;
  {
    FigureSpec f;
    f.file = "fig4_3_octree_vs_depth_fail";
    f.thesis = "Figs 4.3, 4.4";
    f.title = "Spatial subdivision with SSE2 (octree_sse) against depth-fail volumes";
    f.caption = "octree_sse with static lights (its case) and with dynamic lights, beside "
                "depth_fail. This build has one octree variant, with SSE2 silhouettes, so Figs "
                "4.3 (without SSE2) and 4.4 (with) are one figure here.";
    const std::vector<FigureSeries> candidates = {
        by_lights(m, "shadows.octree_sse", LightKind::kStatic, 1, 1 << 20, "octree_sse, static"),
        by_lights(m, "shadows.octree_sse", LightKind::kDynamic, 1, 1 << 20,
                  "octree_sse, dynamic"),
        by_lights(m, "shadows.depth_fail", LightKind::kDynamic, 1, 1 << 20, "depth_fail")};
    for (const FigureSeries& s : candidates) {
      if (!s.points.empty()) f.series.push_back(s);
    }
    if (f.series.empty()) {
      out.missing.push_back({f.thesis, f.title, "not measured on this machine"});
    } else {
      f.xlabel = "lights";
      f.ylabel = "FPS";
      f.caption += " Reference scene " + m.reference().describe() + ".";
      out.figures.push_back(f);
    }
  }
  add_lights_figure(m, out,
                    {"fig4_5_shadows_1_8", "Fig 4.5", "Every shadow algorithm, 1-8 dynamic lights",
                     "", "", "", {}, 0, "", false, true, false},
                    kShadowVariants, 1, 8);
  add_lights_figure(m, out,
                    {"fig4_6_shadows_8_16", "Fig 4.6",
                     "Every shadow algorithm, 8-16 dynamic lights", "", "", "", {}, 0, "", false,
                     true, false},
                    kShadowVariants, 8, 16);
  {
    FigureSpec f;
    f.file = "fig_polygons_shadows";
    f.thesis = "Frame time vs polygons";
    f.title = "Frame time against the mesh's polygons, 1 dynamic light";
    f.caption = "Median frame time of each shadow algorithm and of the base frame with the "
                "tiger, car, shapes and battleship meshes measured, at the reference resolution (" +
                std::to_string(m.reference().width) + "x" + std::to_string(m.reference().height) +
                ").";
    std::vector<std::string> variants = kShadowVariants;
    variants.insert(variants.begin(), "frame.base");
    for (const std::string& v : variants) {
      FigureSeries s;
      s.title = short_name(v);
      for (const MeasuredPoint& p : m.by_polygons(v, 1)) {
        s.points.emplace_back(static_cast<double>(p.polygons), p.frame_ms);
      }
      if (s.points.size() >= 2) f.series.push_back(std::move(s));
    }
    if (f.series.empty()) {
      out.missing.push_back({f.thesis, f.title, "not measured on this machine (two meshes needed)"});
    } else {
      f.xlabel = "polygons";
      f.ylabel = "frame time (ms)";
      out.figures.push_back(f);
    }
  }
  const std::vector<std::string> four = {"low", "medium", "high", "very_high"};
  const std::vector<std::string> three = {"low", "medium", "high"};
  struct Group {
    const char* file;
    const char* thesis;
    const char* title;
    const char* subsystem;
    std::vector<std::string> levels;
    int lo, hi;
  };
  const Group groups[] = {
      {"fig4_7_shading_1_8", "Fig 4.7", "Shader quality groups, 1-8 lights", "shading", four, 1, 8},
      {"fig4_8_shading_9_16", "Fig 4.8", "Shader quality groups, 9-16 lights", "shading", four, 9,
       16},
      {"fig4_9_illumination_5_25", "Fig 4.9", "Local illumination groups, 5-25 lights",
       "illumination", {"low", "high"}, 5, 25},
      {"fig4_10_illumination_30_65", "Fig 4.10", "Local illumination groups, 30-65 lights",
       "illumination", {"low", "high"}, 30, 65},
      {"fig4_11_reflection_1_8", "Fig 4.11", "Reflection and refraction groups, 1-8 lights",
       "reflection", three, 1, 8},
      {"fig4_12_reflection_9_16", "Fig 4.12", "Reflection and refraction groups, 9-16 lights",
       "reflection", three, 9, 16},
      {"fig4_15_post_5_25", "Fig 4.15", "Post-processing groups, 5-25 lights", "post", three, 5,
       25},
  };
  for (const Group& g : groups) {
    FigureSpec f;
    f.file = g.file;
    f.thesis = g.thesis;
    f.title = g.title;
    add_lights_figure(m, out, f, qualified(g.subsystem, g.levels), g.lo, g.hi);
  }
  const std::vector<std::string> physics = {"off", "low", "high", "very_high"};
  for (const char* device : {"gpu", "cpu"}) {
    const std::string d = device;
    FigureSpec f;
    f.file = "fig4_13_physics_" + d;
    f.thesis = d == "gpu" ? "Fig 4.13a" : "Fig 4.13b";
    f.title = "Physics levels on the " + d + ", by interacting objects";
    add_quantity_figure(m, out, f, qualified("physics." + d, physics), "objects");
    FigureSpec p;
    p.file = "fig4_14_particles_" + d;
    p.thesis = d == "gpu" ? "Fig 4.14a" : "Fig 4.14b";
    p.title = "Particle levels on the " + d + ", by particles";
    add_quantity_figure(m, out, p, qualified("particles." + d, four), "particles");
  }
  return out;
}

FigureSet replay_figures(const ReplayReport& report) {
  FigureSet out;
  for (const ScenarioResult& s : report.scenarios) {
    FigureSpec f = scenario_figure("fig5_replay_", s.id);
    f.title = s.id + " (" + s.subsystem + "): FPS of the selected variant over the scenario";
    f.caption = "Each step of the scenario forward, then in reverse, frame by frame: the FPS "
                "of the variant in place at each evaluation of the closed loop (hysteresis on; "
                "the selection sets the next frame's load), from the model's prediction and "
                "from the measured frames (when the mode ran them); and, per step, the FPS of "
                "the thesis's selection.";
    f.xlabel = "step (forward, then reverse), evaluations within each step";
    f.ylabel = "FPS";
    FigureSeries model{"model: closed loop", {}, false, {}};
    FigureSeries real{"real: closed loop", {}, false, {}};
    FigureSeries thesis{"model: the thesis's selection", {}, false, {}};
    double budget_ms = 0;
    auto trace = [](const Judgement& j, std::size_t step, FigureSeries& series) {
      if (!j.available) return;
      const double n = static_cast<double>(j.fps_trace.size());
      for (std::size_t e = 0; e < j.fps_trace.size(); ++e) {
        if (std::isfinite(j.fps_trace[e])) {
          series.points.emplace_back(static_cast<double>(step + 1) + static_cast<double>(e) / n,
                                     j.fps_trace[e]);
        }
      }
    };
    for (std::size_t i = 0; i < s.steps.size(); ++i) {
      const StepResult& r = s.steps[i];
      budget_ms = r.budget_ms;
      trace(r.model, i, model);
      trace(r.real, i, real);
      for (const Alternative& a : r.alternatives) {
        const double x = static_cast<double>(i + 1);
        if (r.model.available && a.variant == r.expected && std::isfinite(a.predicted_ms) &&
            a.predicted_ms > 0) {
          thesis.points.emplace_back(x, 1000.0 / a.predicted_ms);
        }
      }
    }
    for (FigureSeries* series : {&model, &thesis, &real}) {
      if (!series->points.empty()) f.series.push_back(*series);
    }
    if (f.series.empty()) {
      out.missing.push_back({f.thesis, f.title,
                             "no frame time for the selected variants (no model or measurement "
                             "of them on this machine)"});
      continue;
    }
    if (budget_ms > 0) {
      f.hline = 1000.0 / budget_ms;
      f.hline_title = "budget";
    }
    out.figures.push_back(std::move(f));
  }
  return out;
}

FigureSet live_figures(const std::vector<LiveScenarioRun>& runs) {
  FigureSet out;
  for (const LiveScenarioRun& s : runs) {
    FigureSpec f = scenario_figure("fig5_live_", s.id);
    f.title = s.id + " (" + s.subsystem + "): the live engine's FPS, frame by frame";
    f.caption = "Each step of the scenario forward, then in reverse, in one live engine that runs on over "
                "the steps: the FPS of every frame drawn (the simulations' steps and a switch's stall "
                "included), the variant in place written where the engine's selection changes (and at "
                "the first frame), the budget dashed. The selector read the frames just drawn.";
    f.xlabel = "step (forward, then reverse), frames within each step";
    f.ylabel = "FPS";
    FigureSeries fps{"live engine: FPS per frame", {}, false, {}};
    FigureSeries marks{"selection", {}, true, {}};
    double budget_ms = 0;
    std::string in_place;
    for (std::size_t i = 0; i < s.steps.size(); ++i) {
      const LiveRun& r = s.steps[i].run;
      budget_ms = r.budget_ms;
      const double n = static_cast<double>(r.frames.size());
      for (std::size_t k = 0; k < r.frames.size(); ++k) {
        const LiveFrame& fr = r.frames[k];
        if (!(fr.frame_ms > 0) || !std::isfinite(fr.frame_ms)) continue;
        const double x = static_cast<double>(i + 1) + static_cast<double>(k) / n;
        const double y = 1000.0 / fr.frame_ms;
        fps.points.emplace_back(x, y);
        const auto sel = fr.selection.find(s.subsystem);
        const std::string v = sel != fr.selection.end() ? sel->second : "";
        if (v != in_place) {
          marks.points.emplace_back(x, y);
          marks.point_labels.push_back(v);
          in_place = v;
        }
      }
    }
    if (fps.points.empty()) {
      out.missing.push_back({f.thesis, f.title, "no frame drawn"});
      continue;
    }
    f.series.push_back(std::move(fps));
    f.series.push_back(std::move(marks));
    if (budget_ms > 0) {
      f.hline = 1000.0 / budget_ms;
      f.hline_title = "budget";
    }
    out.figures.push_back(std::move(f));
  }
  return out;
}

std::string data_file_text(const FigureSpec& f) {
  std::ostringstream out;
  out.precision(10);
  for (std::size_t i = 0; i < f.series.size(); ++i) {
    if (i > 0) out << "\n\n";
    const FigureSeries& s = f.series[i];
    out << "# " << s.title << "\n";
    for (std::size_t p = 0; p < s.points.size(); ++p) {
      out << s.points[p].first << " " << s.points[p].second;
      if (p < s.point_labels.size()) {
        std::string label = s.point_labels[p];
        label.erase(std::remove(label.begin(), label.end(), '"'), label.end());
        out << " \"" << label << "\"";
      }
      out << "\n";
    }
  }
  return out.str();
}

std::string gnuplot_script(const FigureSpec& f, const std::string& data_path,
                           const std::string& svg_path) {
  std::ostringstream g;
  g << "set terminal svg size 720,440 dynamic font 'sans,11' background '#ffffff'\n";
  g << "set termoption noenhanced\n";
  g << "set output " << quoted(svg_path) << "\n";
  g << "set title " << quoted(f.title) << " noenhanced\n";
  g << "set xlabel " << quoted(f.xlabel) << " noenhanced\n";
  g << "set ylabel " << quoted(f.ylabel) << " noenhanced\n";
  g << "set grid\nset key outside right top\nset yrange [0:*]\nset offsets 0, 0, graph 0.08, 0\n";
  if (f.log_x) g << "set logscale x\n";
  if (f.log_y) g << "set logscale y\nset yrange [*:*]\n";
  g << "plot ";
  for (std::size_t i = 0; i < f.series.size(); ++i) {
    if (i > 0) g << ", \\\n     ";
    const FigureSeries& s = f.series[i];
    g << quoted(data_path) << " index " << i << " using 1:2 with "
      << (f.scatter || s.labels ? "points pt 7 ps 1.2" : "linespoints pt 7 ps 0.8 lw 2")
      << " lt " << i + 1 << " title " << quoted(s.title);
    if (s.labels && !s.point_labels.empty()) {
      g << ", \\\n     " << quoted(data_path) << " index " << i
        << " using 1:2:3 with labels offset 0.5,1.2 left rotate by 30 tc lt " << i + 1 << " notitle";
    } else if (s.labels) {
      g << ", \\\n     " << quoted(data_path) << " index " << i << " using 1:2:("
        << quoted(s.title) << ") with labels offset 1,0.7 left tc lt " << i + 1 << " notitle";
    }
  }
  if (f.hline > 0) {
    g << ", \\\n     " << f.hline << " with lines dt 2 lc rgb '#888888' title "
      << quoted(f.hline_title);
  }
  g << "\nunset output\n";
  return g.str();
}

std::string find_gnuplot() {
  if (const char* env = std::getenv("FRAMEPLAN_GNUPLOT"); env != nullptr && *env != '\0') {
    if (::access(env, X_OK) == 0) return env;
    throw ToolMissing(std::string("FRAMEPLAN_GNUPLOT=") + env +
                      ": not an executable; the report's figures need gnuplot "
                      "(Debian: apt-get install gnuplot-nox, listed in scripts/setup.sh)");
  }
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::string candidate = dir + "/gnuplot";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  throw ToolMissing(
      "gnuplot not found on PATH: the report's figures need gnuplot (Debian: apt-get install "
      "gnuplot-nox, listed in scripts/setup.sh)");
}

void draw_figures(const std::vector<FigureSpec>& figures, const std::string& dir,
                  const std::string& gnuplot) {
  for (const FigureSpec& f : figures) {
    const fs::path base = fs::path(dir) / f.file;
    const std::string data = base.string() + ".dat", script = base.string() + ".gp";
    const std::string svg = base.string() + ".svg";
    {
      std::ofstream d(data), s(script);
      d << data_file_text(f);
      // Relative names inside the script, so the folder can be moved and redrawn.
      s << gnuplot_script(f, f.file + ".dat", f.file + ".svg");
      if (!d.flush() || !s.flush()) throw std::runtime_error(base.string() + ": cannot write");
    }
    // The script names its files relative to the figures folder: a wrapper changes into it.
    int status = 0;
    const std::string err_path = base.string() + ".log";
    const std::string wrapper = base.string() + ".run.gp";
    {
      std::ofstream w(wrapper);
      w << "cd " << quoted(dir) << "\nload " << quoted(f.file + ".gp") << "\n";
    }
    const std::string err = run_and_capture(gnuplot, wrapper, err_path, &status);
    fs::remove(wrapper);
    std::error_code ec;
    const bool drawn = fs::exists(svg, ec) && fs::file_size(svg, ec) > 0;
    if (status != 0 || !drawn) {
      throw std::runtime_error(gnuplot + " failed on " + script + " (status " +
                               std::to_string(status) + "): " + err);
    }
    fs::remove(err_path);
  }
}

}  // namespace frameplan::validate
