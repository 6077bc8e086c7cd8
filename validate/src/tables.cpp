#include "frameplan/validate/tables.h"

#include <algorithm>
#include <cstdio>
#include <optional>
#include <set>

#include "frameplan/model/composition.h"
#include "frameplan/scene/catalog.h"

namespace frameplan::validate {
namespace {

enum class Pick {
  kLoad,               // a load condition: no scene range
  kFastest,            // the fastest variant measured
  kFastestHighQuality, // the fastest above shadow mapping's quality
  kSecondHighQuality,  // the second fastest of those
  kBestWithinBudget,   // the highest quality rank within the frame budget
  kNotUsed,            // the thesis does not use it: shown for its numbers only
};

struct SelectionRow {
  std::string choice;  // qualified variant, or the level for device subsystems ("physics.high")
  std::string shown;   // the thesis's words for the choice
  std::string conditions;
  std::string quantity;  // "lights", "objects", "particles"; "" with kLoad
  long long lo = 0, hi = 0;
  LightKind kind = LightKind::kDynamic;
  Pick pick = Pick::kLoad;
};

std::string fmt(double v, const char* format = "%.0f") {
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string subsystem_of(const std::string& variant) {
  return variant.substr(0, variant.find('.'));
}

// "physics.cpu.high" -> "physics.high"; other variants unchanged.
std::string level_of(const std::string& variant) {
  for (const char* device : {".cpu.", ".gpu."}) {
    const auto at = variant.find(device);
    if (at != std::string::npos) return variant.substr(0, at) + "." + variant.substr(at + 5);
  }
  return variant;
}

int rank_of(const std::string& variant) {
  const auto s = scene::parse_subsystem(subsystem_of(variant));
  if (!s) return -1;
  const auto r = scene::quality_rank(*s, variant.substr(variant.find('.') + 1));
  return r ? *r : -1;
}

std::vector<std::string> variants_of(const std::string& subsystem) {
  std::vector<std::string> out;
  const auto s = scene::parse_subsystem(subsystem);
  if (!s) return out;
  for (std::string_view id : scene::variant_ids(*s)) {
    if (id == "none") continue;
    out.push_back(scene::qualified_name(*s, id));
  }
  return out;
}

// Frame time of `variant` at quantity `q` in the reference scene. Static rows are looked
// up with static lights where the variant has them, else with dynamic ones (an algorithm
// that does not exploit static lights costs the same either way).
std::optional<double> ms_at(const Measurements& m, const std::string& variant,
                            const std::string& quantity, long long q, LightKind kind) {
  if (quantity == "lights") {
    if (kind == LightKind::kStatic) {
      if (const auto s = m.frame_ms(variant, static_cast<int>(q), LightKind::kStatic)) return s;
    }
    return m.frame_ms(variant, static_cast<int>(q), LightKind::kDynamic);
  }
  for (const MeasuredPoint& p : m.by_quantity(variant, quantity)) {
    if ((quantity == "objects" ? p.objects : p.particles) == q) return p.frame_ms;
  }
  return std::nullopt;
}

double budget_ms_of(const Measurements& m, const std::string& variant) {
  for (const MeasuredPoint& p : m.points()) {
    if (p.variant == variant) return 1000.0 / p.budget_fps;
  }
  return 1000.0 / 60.0;
}

std::set<long long> quantities(const Measurements& m, const std::vector<std::string>& variants,
                               const std::string& quantity, long long lo, long long hi,
                               LightKind kind) {
  std::set<long long> out;
  for (const std::string& v : variants) {
    if (quantity == "lights") {
      for (int l : m.light_counts(v, kind)) {
        if (l >= lo && l <= hi) out.insert(l);
      }
      if (kind == LightKind::kStatic) continue;
    } else {
      for (const MeasuredPoint& p : m.by_quantity(v, quantity)) {
        const long long q = quantity == "objects" ? p.objects : p.particles;
        if (q >= lo && q <= hi) out.insert(q);
      }
    }
  }
  return out;
}

// The variant the row's criterion picks at `q`, or "" when nothing qualifies.
std::string pick_at(const Measurements& m, const SelectionRow& row,
                    const std::vector<std::string>& candidates, long long q) {
  std::vector<std::pair<double, std::string>> timed;  // frame ms, variant
  for (const std::string& v : candidates) {
    if (const auto ms = ms_at(m, v, row.quantity, q, row.kind)) timed.emplace_back(*ms, v);
  }
  std::sort(timed.begin(), timed.end());
  const int shadow_map_rank = rank_of("shadows.shadow_map");
  switch (row.pick) {
    case Pick::kFastest:
      return timed.empty() ? "" : timed.front().second;
    case Pick::kFastestHighQuality:
    case Pick::kSecondHighQuality: {
      int seen = 0;
      for (const auto& [ms, v] : timed) {
        if (rank_of(v) <= shadow_map_rank) continue;
        if (row.pick == Pick::kFastestHighQuality || ++seen == 2) return v;
      }
      return "";
    }
    case Pick::kBestWithinBudget: {
      std::string best;
      for (const auto& [ms, v] : timed) {
        if (ms > budget_ms_of(m, v)) continue;
        if (best.empty() || rank_of(v) > rank_of(best) ||
            (rank_of(v) == rank_of(best) && v < best)) {
          best = v;
        }
      }
      return best;
    }
    case Pick::kLoad:
    case Pick::kNotUsed:
      break;
  }
  return "";
}

const char* pick_words(Pick p) {
  switch (p) {
    case Pick::kFastest:
      return "fastest measured";
    case Pick::kFastestHighQuality:
      return "fastest high-quality (above shadow mapping)";
    case Pick::kSecondHighQuality:
      return "second fastest high-quality";
    case Pick::kBestWithinBudget:
      return "best quality within the frame budget";
    case Pick::kNotUsed:
      return "not used by the thesis";
    case Pick::kLoad:
      break;
  }
  return "a load condition";
}

std::string short_name(const std::string& variant) { return variant.substr(variant.find('.') + 1); }

std::string screenshot_cell(const TableOptions& o, const std::string& variant) {
  if (!o.screenshots_requested) return "-";
  const auto it = o.screenshots.find(variant);
  if (it == o.screenshots.end()) return "not rendered by this build";
  return "![" + short_name(variant) + "](" + it->second + ")";
}

std::vector<std::string> selection_cells(const Measurements& m, const SelectionRow& row,
                                         const TableOptions& o) {
  const std::string subsystem = subsystem_of(row.choice);
  std::vector<std::string> cells = {row.shown, row.conditions};
  if (row.pick == Pick::kLoad) {
    cells.insert(cells.end(), {"(a load state)", "-",
                               "judged by the replay of the X-* scenarios below", "-"});
    cells.push_back(screenshot_cell(o, row.choice));
    return cells;
  }
  std::vector<std::string> candidates;
  for (const std::string& v : variants_of(subsystem)) {
    if (m.has_variant(v)) candidates.push_back(v);
  }
  // The thesis's choice, on every device it was measured on.
  std::vector<std::string> choice_variants;
  for (const std::string& v : candidates) {
    if (level_of(v) == row.choice) choice_variants.push_back(v);
  }
  const std::string range = row.quantity + " " + std::to_string(row.lo) +
                            (row.hi >= 1000000 ? "+" : "-" + std::to_string(row.hi)) +
                            (row.kind == LightKind::kStatic ? " (static)" : "");
  const std::set<long long> qs = quantities(m, choice_variants.empty() ? candidates : choice_variants,
                                            row.quantity, row.lo, row.hi, row.kind);
  if (choice_variants.empty() || qs.empty()) {
    cells.insert(cells.end(), {range, kNotMeasured, kNotMeasured, "-"});
    cells.push_back(screenshot_cell(o, row.choice));
    return cells;
  }
  std::string fps, picks;
  int agree = 0, judged = 0;
  for (long long q : qs) {
    std::string here;
    for (const std::string& v : choice_variants) {
      if (const auto ms = ms_at(m, v, row.quantity, q, row.kind)) {
        here += (here.empty() ? "" : "/") + fmt(1000.0 / *ms);
      }
    }
    fps += (fps.empty() ? "" : ", ") + std::to_string(q) + ": " + (here.empty() ? "n/a" : here);
    if (row.pick == Pick::kNotUsed) continue;
    const std::string p = pick_at(m, row, candidates, q);
    picks += (picks.empty() ? "" : ", ") + std::to_string(q) + ": " +
             (p.empty() ? std::string("none") : short_name(p));
    ++judged;
    if (!p.empty() && level_of(p) == row.choice) ++agree;
  }
  cells.push_back(range);
  cells.push_back(fps);
  if (row.pick == Pick::kNotUsed) {
    cells.push_back("-");
    cells.push_back("-");
  } else {
    cells.push_back(std::string(pick_words(row.pick)) + ": " + picks);
    cells.push_back(agree == judged ? "yes" : agree == 0 ? "**NO**" : "at " + std::to_string(agree) +
                                                                       " of " +
                                                                       std::to_string(judged));
  }
  cells.push_back(screenshot_cell(o, row.choice));
  return cells;
}

ReportTable selection_table(const Measurements& m, const TableOptions& o, const char* id,
                            const char* title, const std::vector<SelectionRow>& rows,
                            const std::string& extra_note = "") {
  ReportTable t;
  t.id = id;
  t.title = title;
  t.note = "Thesis conditions as CLAIMS.md states them; FPS are this machine's measured medians "
           "in the reference scene (" + m.reference().describe() +
           "), per measured count in the row's range (several devices: cpu/gpu). "
           "\"agrees\": the pick equals the thesis's choice at every measured count." +
           extra_note;
  t.header = {"thesis's choice", "thesis's conditions", "range measured", "measured FPS of the "
              "choice", "this machine's pick", "agrees", "screenshot"};
  for (const SelectionRow& r : rows) t.rows.push_back(selection_cells(m, r, o));
  return t;
}

struct Group {
  std::string variant;  // qualified; for device subsystems the level ("particles.high")
  std::string name;
  std::string description;
};

std::string predicted_cell(const Measurements& m, const TableOptions& o, const std::string& variant,
                           const std::string& quantity, const std::vector<long long>& probes) {
  if (o.models == nullptr) return "no models file";
  const auto s = scene::parse_subsystem(subsystem_of(variant));
  if (!s || o.models->variants.count(variant) == 0) return "no model";
  std::string out;
  for (long long q : probes) {
    scene::SceneSpec spec;
    spec.mesh = m.reference().mesh.empty() ? spec.mesh : m.reference().mesh;
    if (m.reference().width > 0) {
      spec.width = m.reference().width;
      spec.height = m.reference().height;
    }
    spec.static_lights = 0;
    if (quantity == "lights") spec.dynamic_lights = static_cast<int>(q);
    if (quantity == "particles") spec.particles = static_cast<int>(q);
    if (quantity == "objects") spec.objects = static_cast<int>(q);
    const std::string id = variant.substr(variant.find('.') + 1);
    spec.effects = {{*s, scene::EffectChoice{false, id}}};
    const model::FramePrediction p = model::predict_frame(*o.models, spec, {{*s, id}});
    if (!p.unmodelled.empty() || !(p.frame_ms > 0)) continue;
    out += (out.empty() ? "" : ", ") + std::to_string(q) + ": " + fmt(1000.0 / p.frame_ms);
  }
  return out.empty() ? "no model" : out;
}

ReportTable group_table(const Measurements& m, const TableOptions& o, const char* id,
                        const char* title, const std::string& quantity,
                        const std::vector<long long>& probes, const std::vector<Group>& groups) {
  ReportTable t;
  t.id = id;
  t.title = title;
  std::string probe_text;
  for (long long q : probes) probe_text += (probe_text.empty() ? "" : ", ") + std::to_string(q);
  t.note = "Measured: median FPS of the reference scene (" + m.reference().describe() +
           ") at every " + quantity + " count measured. Models: predicted FPS at the thesis's " +
           quantity + " counts (" + probe_text + ").";
  t.header = {"group", "thesis's description", "measured FPS (" + quantity + ": FPS)",
              "models' FPS", "screenshot"};
  for (const Group& g : groups) {
    std::vector<std::string> variants;
    for (const std::string& v : variants_of(subsystem_of(g.variant))) {
      if (level_of(v) == g.variant && m.has_variant(v)) variants.push_back(v);
    }
    std::string measured;
    for (const std::string& v : variants) {
      std::string one;
      if (quantity == "lights") {
        for (int l : m.light_counts(v, LightKind::kDynamic)) {
          one += (one.empty() ? "" : ", ") + std::to_string(l) + ": " +
                 fmt(1000.0 / *m.frame_ms(v, l, LightKind::kDynamic));
        }
      } else {
        for (const MeasuredPoint& p : m.by_quantity(v, quantity)) {
          one += (one.empty() ? "" : ", ") +
                 std::to_string(quantity == "objects" ? p.objects : p.particles) + ": " +
                 fmt(p.fps());
        }
      }
      if (variants.size() > 1) one = short_name(v) + " " + one;
      measured += (measured.empty() ? "" : "; ") + one;
    }
    std::string predicted = variants.empty() ? "" : predicted_cell(m, o, variants.front(), quantity, probes);
    if (variants.empty()) predicted = predicted_cell(m, o, g.variant, quantity, probes);
    t.rows.push_back({g.name, g.description, measured.empty() ? kNotMeasured : measured, predicted,
                      screenshot_cell(o, variants.empty() ? g.variant : variants.front())});
  }
  return t;
}

constexpr long long kAny = 1000000;

}  // namespace

std::vector<ReportTable> thesis_tables(const Measurements& m, const TableOptions& o) {
  std::vector<ReportTable> out;
  out.push_back(selection_table(
      m, o, "T4.2", "Shadow algorithms of choice",
      {
          {"shadows.octree_sse", "Rautenbach et al. (octree + SSE2)",
           "all areas lit by static lights", "lights", 1, kAny, LightKind::kStatic, Pick::kFastest},
          {"shadows.chan_durand", "Chan & Durand",
           "<= 8 dynamic lights, high quality, casters near", "lights", 1, 8, LightKind::kDynamic,
           Pick::kFastestHighQuality},
          {"shadows.shadow_map", "shadow mapping", "> 2 and < 14 dynamic lights, casters far",
           "lights", 3, 13, LightKind::kDynamic, Pick::kFastest},
          {"shadows.chan_durand", "Chan & Durand", ">= 14 dynamic lights, near or far", "lights",
           14, kAny, LightKind::kDynamic, Pick::kFastest},
          {"shadows.chan_durand", "Chan & Durand", ">= 9 dynamic lights, high quality", "lights",
           9, kAny, LightKind::kDynamic, Pick::kFastestHighQuality},
          {"shadows.mccool", "McCool (second best, not used)",
           "1-8 lights, high quality: second best choice", "lights", 1, 8, LightKind::kDynamic,
           Pick::kSecondHighQuality},
          {"shadows.thakur", "Thakur et al. (second best, not used)",
           "1-8 lights, high quality: second best choice", "lights", 1, 8, LightKind::kDynamic,
           Pick::kSecondHighQuality},
          {"shadows.depth_fail", "basic stencil volumes (depth-fail)", "not used", "lights", 1,
           kAny, LightKind::kDynamic, Pick::kNotUsed},
      },
      " Static rows compare octree_sse with static lights against the other algorithms with "
      "the same number of dynamic lights (they do not exploit static lights). The thesis cites "
      "this table as \"Table 4.4\" in 5.2.1 (a slip)."));
  out.push_back(group_table(
      m, o, "T4.3", "Shader effect quality groupings", "lights", {1, 8, 16},
      {{"shading.low", "Low", "light map + directional (local) lighting"},
       {"shading.medium", "Medium", "Low + normal/bump mapping + specular highlights + volumetric "
                                    "fog"},
       {"shading.high", "High", "Medium with a detailed per-pixel lighting model replacing the "
                                "light map + ambient occlusion"},
       {"shading.very_high", "Very High", "High + HDR lighting (float channels, tone mapping) + "
                                          "parallax mapping"}}));
  out.push_back(selection_table(
      m, o, "T4.4", "Shader quality selections",
      {{"shading.low", "Low", "GPU heavily overburdened and others need resources", "", 0, 0,
        LightKind::kDynamic, Pick::kLoad},
       {"shading.medium", "Medium", "GPU at 100% but nothing else needs resources", "", 0, 0,
        LightKind::kDynamic, Pick::kLoad},
       {"shading.high", "High", "GPU not fully used, 1-8 lights, high quality, Very High would "
                                "overburden", "lights", 1, 8, LightKind::kDynamic,
        Pick::kBestWithinBudget},
       {"shading.very_high", "Very High", "< 8 lights and resources allow HDR and parallax",
        "lights", 1, 7, LightKind::kDynamic, Pick::kBestWithinBudget}}));
  out.push_back(group_table(
      m, o, "T4.5", "Lighting quality groupings", "lights", {5, 25, 50, 65},
      {{"illumination.low", "Low", "limits the number of light sources"},
       {"illumination.high", "High", "all lights + occlusion of local lights (ambient-occlusion "
                                     "like); diffuse per-pixel model"}}));
  out.push_back(selection_table(
      m, o, "T4.6", "Local illumination quality selections",
      {{"illumination.low", "Low", "GPU heavily overburdened and others need resources", "", 0, 0,
        LightKind::kDynamic, Pick::kLoad},
       {"illumination.low", "Low", "more than 50 lights", "lights", 51, kAny, LightKind::kDynamic,
        Pick::kBestWithinBudget},
       {"illumination.high", "High", "GPU not fully used, <= 50 lights, high quality", "lights", 1,
        50, LightKind::kDynamic, Pick::kBestWithinBudget}}));
  out.push_back(group_table(
      m, o, "T4.7", "Reflection and refraction quality groupings", "lights", {1, 8, 16},
      {{"reflection.low", "Low", "GPU environment mapping"},
       {"reflection.medium", "Medium", "environment (cube) mapping computed on the CPU, freeing "
                                       "the GPU"},
       {"reflection.high", "High", "refractive environment mapping + Fresnel + chromatic "
                                   "dispersion"}}));
  out.push_back(selection_table(
      m, o, "T4.8", "Reflection and refraction quality selections",
      {{"reflection.low", "Low", "GPU heavily overburdened and the CPU full or cannot help", "", 0,
        0, LightKind::kDynamic, Pick::kLoad},
       {"reflection.medium", "Medium", "GPU full, more resources needed, the CPU has room", "", 0,
        0, LightKind::kDynamic, Pick::kLoad},
       {"reflection.high", "High", "GPU not full, 1-7 lights, high quality", "lights", 1, 7,
        LightKind::kDynamic, Pick::kBestWithinBudget}}));
  out.push_back(selection_table(
      m, o, "T4.9", "Physics quality selections",
      {{"physics.off", "Very Basic", "GPU overburdened and CPU full", "", 0, 0,
        LightKind::kDynamic, Pick::kLoad},
       {"physics.low", "Low", "GPU full or CPU full, nothing else needs resources", "", 0, 0,
        LightKind::kDynamic, Pick::kLoad},
       {"physics.high", "High", "GPU or CPU not full, 1-125 objects, high quality, Very High "
                                "would overburden", "objects", 1, 125, LightKind::kDynamic,
        Pick::kBestWithinBudget},
       {"physics.very_high", "Very High", "resources not needed for graphics, no perceivable "
                                          "slowdown", "", 0, 0, LightKind::kDynamic, Pick::kLoad}},
      " Rule 3 of the thesis says \"GPU and/or GPU\" (CPU and/or GPU meant)."));
  out.push_back(group_table(
      m, o, "T4.10", "Particle effects quality groupings", "particles", {1500, 6000, 9000},
      {{"particles.low", "Low", "75% reduction in effect quality"},
       {"particles.medium", "Medium", "50% reduction"},
       {"particles.high", "High", "25% reduction"},
       {"particles.very_high", "Very High", "no reduction"}}));
  out.push_back(selection_table(
      m, o, "T4.11", "Effect (particle) quality selections",
      {{"particles.low", "Low", "GPU overburdened and CPU full", "", 0, 0, LightKind::kDynamic,
        Pick::kLoad},
       {"particles.medium", "Medium", "GPU full or CPU full, nothing else needs resources", "", 0,
        0, LightKind::kDynamic, Pick::kLoad},
       {"particles.high", "High", "GPU or CPU not full, 1500-7500 particles, high quality, Very "
                                  "High would overburden", "particles", 1500, 7500,
        LightKind::kDynamic, Pick::kBestWithinBudget},
       {"particles.very_high", "Very High", "resources not needed for graphics, no perceivable "
                                            "slowdown", "", 0, 0, LightKind::kDynamic,
        Pick::kLoad}},
      " Particle rule 3 of the thesis concludes \"High Physics Simulation\" (High Particle "
      "meant)."));
  out.push_back(group_table(
      m, o, "T4.12", "Post-processing effects quality groupings", "lights", {5, 15, 25},
      {{"post.low", "Low", "minimal-intensity bloom + displacement mapping"},
       {"post.medium", "Medium", "+ ambient occlusion + high-intensity bloom"},
       {"post.high", "High", "+ depth of field + halo"}}));
  out.push_back(selection_table(
      m, o, "T4.13", "Post-processing quality selections",
      {{"post.low", "Low", "GPU heavily overburdened", "", 0, 0, LightKind::kDynamic, Pick::kLoad},
       {"post.medium", "Medium", "GPU full but nothing else needs resources", "", 0, 0,
        LightKind::kDynamic, Pick::kLoad},
       {"post.high", "High (the thesis: \"Very High\", a slip)",
        "< 15 lights and resources allow AO, DoF, displacement, halo and bloom", "lights", 1, 14,
        LightKind::kDynamic, Pick::kBestWithinBudget}}));
  return out;
}

}  // namespace frameplan::validate
