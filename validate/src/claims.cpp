#include "frameplan/validate/claims.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

namespace frameplan::validate {
namespace {

std::string num(double v, const char* format = "%.0f") {
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string percent(double share) {
  return (share >= 0 ? "+" : "") + num(100.0 * share) + "%";
}

std::optional<double> fps_at(const Measurements& m, const std::string& variant, int lights,
                             LightKind kind = LightKind::kDynamic) {
  const auto ms = m.frame_ms(variant, lights, kind);
  if (!ms || !(*ms > 0)) return std::nullopt;
  return 1000.0 / *ms;
}

// The light counts every one of `variants` was measured at (dynamic), within [lo, hi].
std::vector<int> common_counts(const Measurements& m, const std::vector<std::string>& variants,
                               int lo, int hi) {
  std::vector<int> out;
  if (variants.empty()) return out;
  for (int l : m.light_counts(variants.front(), LightKind::kDynamic)) {
    if (l < lo || l > hi) continue;
    bool all = true;
    for (const std::string& v : variants) all = all && fps_at(m, v, l).has_value();
    if (all) out.push_back(l);
  }
  return out;
}

std::vector<std::string> measured_of(const Measurements& m, std::vector<std::string> variants) {
  std::erase_if(variants, [&](const std::string& v) { return !m.has_variant(v); });
  return variants;
}

ClaimVerdict start(const char* id, const char* statement, const char* figure, const char* how) {
  ClaimVerdict c;
  c.id = id;
  c.statement = statement;
  c.figure = figure;
  c.how = how;
  return c;
}

ClaimVerdict missing(ClaimVerdict c, const std::string& what) {
  c.verdict = Verdict::kNotMeasurable;
  c.measured = "not measured on this machine: " + what;
  return c;
}

void judge(ClaimVerdict& c, bool holds) { c.verdict = holds ? Verdict::kHolds : Verdict::kDoesNotHold; }

std::string fps_list(const Measurements& m, const std::string& variant,
                     const std::vector<int>& counts, LightKind kind = LightKind::kDynamic) {
  std::string s = variant + ":";
  for (int l : counts) {
    const auto f = fps_at(m, variant, l, kind);
    s += " " + std::to_string(l) + "L " + (f ? num(*f) : std::string("n/a"));
  }
  return s + " FPS";
}

ClaimVerdict c1(const Measurements& m) {
  ClaimVerdict c = start(
      "C1", "Rautenbach spatial subdivision, static lights, vs depth-fail volumes: +40% FPS at 1 "
      "light, +200% at 8 lights.",
      "Fig 4.3",
      "gain = FPS(octree_sse, static lights) / FPS(depth_fail, dynamic lights) - 1 at 1 and 8 "
      "lights; holds when both gains are positive and the gain at 8 lights exceeds the gain at 1");
  const auto o1 = fps_at(m, "shadows.octree_sse", 1, LightKind::kStatic);
  const auto o8 = fps_at(m, "shadows.octree_sse", 8, LightKind::kStatic);
  const auto d1 = fps_at(m, "shadows.depth_fail", 1);
  const auto d8 = fps_at(m, "shadows.depth_fail", 8);
  if (!o1 || !o8 || !d1 || !d8) {
    return missing(c, "octree_sse with 1 and 8 static lights and depth_fail with 1 and 8 "
                      "dynamic lights");
  }
  const double g1 = *o1 / *d1 - 1, g8 = *o8 / *d8 - 1;
  judge(c, g1 > 0 && g8 > 0 && g8 > g1);
  c.measured = percent(g1) + " at 1 light (" + num(*o1) + " vs " + num(*d1) + " FPS), " +
               percent(g8) + " at 8 (" + num(*o8) + " vs " + num(*d8) +
               " FPS); thesis +40% and +200%";
  return c;
}

ClaimVerdict c2(const Measurements& m) {
  ClaimVerdict c = start(
      "C2", "Rautenbach with SSE2 is better still; best for statically lit scenes; needs octree "
      "construction time; with dynamic lights its cost is comparable to basic stencil volumes.",
      "Fig 4.4",
      "octree_sse with static lights faster than every other shadow algorithm measured at each "
      "light count, and with dynamic lights within 25% of depth_fail's FPS at each count");
  const std::vector<std::string> others =
      measured_of(m, {"shadows.depth_fail", "shadows.shadow_map", "shadows.mccool",
                      "shadows.thakur", "shadows.chan_durand"});
  const std::vector<int> counts = m.light_counts("shadows.octree_sse", LightKind::kStatic);
  const std::vector<int> dyn = common_counts(m, {"shadows.octree_sse", "shadows.depth_fail"}, 1,
                                             1 << 20);
  if (counts.empty() || others.empty() || dyn.empty()) {
    return missing(c, "octree_sse with static and dynamic lights beside depth_fail");
  }
  bool fastest = true;
  int compared = 0;
  std::string slower_at;
  for (int l : counts) {
    const double o = *fps_at(m, "shadows.octree_sse", l, LightKind::kStatic);
    for (const std::string& v : others) {
      const auto f = fps_at(m, v, l);
      if (!f) continue;
      ++compared;
      if (*f >= o) {
        fastest = false;
        slower_at += " " + v + " at " + std::to_string(l) + "L (" + num(*f) + " vs " + num(o) + ")";
      }
    }
  }
  double worst = 0;
  for (int l : dyn) {
    const double r = *fps_at(m, "shadows.octree_sse", l) / *fps_at(m, "shadows.depth_fail", l) - 1;
    if (std::abs(r) > std::abs(worst)) worst = r;
  }
  const bool comparable = std::abs(worst) <= kComparable;
  judge(c, compared > 0 && fastest && comparable);
  c.measured = std::string("static: ") +
               (fastest ? "fastest at every count" : "not the fastest:" + slower_at) + "; " +
               fps_list(m, "shadows.octree_sse", counts, LightKind::kStatic) +
               " (static); dynamic vs depth_fail: largest difference " + percent(worst);
  return c;
}

const std::vector<std::string>& volume_based() {
  static const std::vector<std::string> v = {"shadows.depth_fail", "shadows.mccool",
                                             "shadows.thakur", "shadows.octree_sse"};
  return v;
}

ClaimVerdict c3(const Measurements& m) {
  ClaimVerdict c = start(
      "C3", "Chan & Durand is second best with a single light for high-quality shadows; "
      "degrades as lights are added; beats all other volume-based algorithms up to 8 lights.",
      "Fig 4.5",
      "chan_durand faster than every other volume-based algorithm measured (depth_fail, mccool, "
      "thakur, octree_sse with dynamic lights) at each count 1-8, and its FPS falls with each "
      "added light count");
  const std::vector<std::string> others = measured_of(m, volume_based());
  if (!m.has_variant("shadows.chan_durand") || others.empty()) {
    return missing(c, "chan_durand beside a volume-based algorithm");
  }
  std::vector<std::string> all = others;
  all.push_back("shadows.chan_durand");
  const std::vector<int> counts = common_counts(m, {"shadows.chan_durand"}, 1, 8);
  if (counts.empty()) return missing(c, "chan_durand with 1-8 dynamic lights");
  bool beats = true, degrades = true;
  std::string losses;
  double previous = 0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    const int l = counts[i];
    const double cd = *fps_at(m, "shadows.chan_durand", l);
    if (i > 0 && cd >= previous) degrades = false;
    previous = cd;
    for (const std::string& v : others) {
      const auto f = fps_at(m, v, l);
      if (f && *f >= cd) {
        beats = false;
        losses += std::string(losses.empty() ? " " : ", ") + v + " " + num(*f) + " at " +
                  std::to_string(l) + "L";
      }
    }
  }
  judge(c, beats && degrades);
  c.measured = fps_list(m, "shadows.chan_durand", counts) + "; " +
               (beats ? "faster than every volume-based algorithm"
                      : "slower than:" + losses) +
               (degrades ? "; falls with lights" : "; does not fall with every light count");
  return c;
}

// The map-size half reads shadow_map's frame time at several map sizes from the accuracy
// series (`frameplan accuracy --map-sizes`, or the report's own run): it holds when the
// largest size costs at least 5% more frame time than the smallest and no size is 5%
// cheaper than a smaller one (5%: the spread of repeated frame medians on a shared
// machine).
ClaimVerdict c4(const Measurements& m, const std::vector<AccuracySubsystem>& accuracy) {
  ClaimVerdict c = start(
      "C4", "Shadow mapping is only slightly worse than Chan & Durand at 1 light "
      "(low-resolution maps); a higher map resolution costs frame rate.",
      "Fig 4.5",
      "at 1 light FPS(shadow_map) <= FPS(chan_durand) and >= 80% of it; and shadow_map's frame "
      "time grows with its map size (the largest measured at least 5% above the smallest, no "
      "size 5% below a smaller one; the accuracy-against-time series)");
  std::vector<AccuracyPoint> series;
  for (const AccuracySubsystem& a : accuracy) {
    if (a.subsystem != "shadows") continue;
    for (const AccuracyPoint& p : a.points) {
      if (p.variant == "shadows.shadow_map" && p.map_size > 0) series.push_back(p);
    }
  }
  std::sort(series.begin(), series.end(),
            [](const AccuracyPoint& a, const AccuracyPoint& b) { return a.map_size < b.map_size; });
  std::string sizes;
  bool costs = series.size() >= 2;
  for (std::size_t i = 0; i < series.size(); ++i) {
    char iou[16];
    std::snprintf(iou, sizeof iou, "%.3f", 1.0 - series[i].error);
    sizes += std::string(i == 0 ? "" : ", ") + std::to_string(series[i].map_size) + "^2 " +
             num(series[i].cost_ms, "%.2f") + " ms (IoU " + iou + ")";
    for (std::size_t j = 0; j < i; ++j) {
      if (series[i].cost_ms < 0.95 * series[j].cost_ms) costs = false;
    }
  }
  if (costs) costs = series.back().cost_ms >= 1.05 * series.front().cost_ms;
  const std::string size_text =
      series.size() >= 2 ? "; shadow_map by map size: " + sizes
                         : "; the map-size half not measured (no shadow_map frame times at two "
                           "or more map sizes)";
  const auto sm = fps_at(m, "shadows.shadow_map", 1);
  const auto cd = fps_at(m, "shadows.chan_durand", 1);
  if (!sm || !cd) {
    ClaimVerdict out = missing(c, "shadow_map and chan_durand with 1 dynamic light");
    out.measured += size_text;
    return out;
  }
  const double r = *sm / *cd;
  const bool slightly_worse = r <= 1.0 && r >= 1.0 - kSlightly;
  // Without the series the verdict is the first half's, and says so.
  judge(c, slightly_worse && (series.size() < 2 || costs));
  c.measured = "shadow_map " + num(*sm) + " FPS, chan_durand " + num(*cd) + " FPS at 1 light (" +
               percent(r - 1) + (slightly_worse ? ", slightly worse" : ", not slightly worse") +
               ")" + size_text + (series.size() >= 2 ? (costs ? ": costs frame rate" : ": does not cost frame rate") : "");
  return c;
}

ClaimVerdict c5(const Measurements& m) {
  ClaimVerdict c = start(
      "C5", "McCool (and Thakur) is the second-best choice for 1-8 lights with high quality.",
      "Fig 4.5",
      "among the high-quality algorithms measured (all but shadow_map; dynamic lights) McCool "
      "or Thakur is the second fastest at every count 1-8");
  const std::vector<std::string> hq =
      measured_of(m, {"shadows.depth_fail", "shadows.mccool", "shadows.thakur",
                      "shadows.chan_durand", "shadows.octree_sse"});
  if (!m.has_variant("shadows.mccool") && !m.has_variant("shadows.thakur")) {
    return missing(c, "mccool or thakur");
  }
  if (hq.size() < 2) return missing(c, "two high-quality algorithms");
  std::vector<int> counts;
  for (int l = 1; l <= 8; ++l) {
    int n = 0;
    for (const std::string& v : hq) n += fps_at(m, v, l) ? 1 : 0;
    if (n >= 2) counts.push_back(l);
  }
  if (counts.empty()) return missing(c, "two high-quality algorithms at a count 1-8");
  bool holds = true;
  std::string seconds;
  for (int l : counts) {
    std::vector<std::pair<double, std::string>> ranked;
    for (const std::string& v : hq) {
      if (const auto f = fps_at(m, v, l)) ranked.emplace_back(*f, v);
    }
    std::sort(ranked.rbegin(), ranked.rend());
    const std::string& second = ranked[1].second;
    holds = holds && (second == "shadows.mccool" || second == "shadows.thakur");
    seconds += " " + std::to_string(l) + "L " + second.substr(8) + " (fastest " +
               ranked[0].second.substr(8) + ")";
  }
  judge(c, holds);
  c.measured = "second fastest high-quality:" + seconds;
  return c;
}

ClaimVerdict c6(const Measurements& m) {
  ClaimVerdict c = start(
      "C6", "9-16 lights: rapid FPS decrease for all; shadow mapping best for dynamic lights up to "
      "14 when quality matters less; Chan & Durand better from 14 lights on.",
      "Fig 4.6",
      "every algorithm loses at least 30% of its FPS from 8 to 16 lights; shadow_map faster than "
      "chan_durand at each measured count 9-13 (8 when none is measured there), chan_durand "
      "faster than shadow_map at each measured count >= 14");
  const std::vector<std::string> all =
      measured_of(m, {"shadows.depth_fail", "shadows.shadow_map", "shadows.mccool",
                      "shadows.thakur", "shadows.chan_durand", "shadows.octree_sse"});
  std::vector<int> mid = common_counts(m, {"shadows.shadow_map", "shadows.chan_durand"}, 9, 13);
  if (mid.empty()) mid = common_counts(m, {"shadows.shadow_map", "shadows.chan_durand"}, 8, 8);
  const std::vector<int> high =
      common_counts(m, {"shadows.shadow_map", "shadows.chan_durand"}, 14, 1 << 20);
  if (mid.empty() || high.empty()) {
    return missing(c, "shadow_map and chan_durand at 8-13 and at 14 or more dynamic lights");
  }
  bool rapid = true;
  int decreases = 0;
  std::string drops;
  for (const std::string& v : all) {
    const auto a = fps_at(m, v, 8), b = fps_at(m, v, 16);
    if (!a || !b) continue;
    ++decreases;
    const double loss = 1 - *b / *a;
    rapid = rapid && loss >= kRapid;
    drops += " " + v.substr(8) + " " + percent(-loss);
  }
  bool sm_first = true, cd_after = true;
  for (int l : mid) sm_first = sm_first && *fps_at(m, "shadows.shadow_map", l) > *fps_at(m, "shadows.chan_durand", l);
  for (int l : high) cd_after = cd_after && *fps_at(m, "shadows.chan_durand", l) > *fps_at(m, "shadows.shadow_map", l);
  judge(c, decreases > 0 && rapid && sm_first && cd_after);
  c.measured = "8 to 16 lights:" + drops + "; " +
               fps_list(m, "shadows.shadow_map", mid) + " vs " +
               fps_list(m, "shadows.chan_durand", mid) + "; at >= 14: " +
               fps_list(m, "shadows.shadow_map", high) + " vs " +
               fps_list(m, "shadows.chan_durand", high);
  return c;
}

bool meets_budget(const Measurements& m, const std::string& variant, int lights) {
  for (const MeasuredPoint& p : m.points()) {
    if (p.variant == variant && p.lights() == lights && p.light_kind() == LightKind::kDynamic &&
        p.mesh == m.reference_of(variant).mesh && p.width == m.reference_of(variant).width &&
        p.height == m.reference_of(variant).height) {
      m.read(p);
      return p.frame_ms <= 1000.0 / p.budget_fps;
    }
  }
  return false;
}

// Light-count groups (C7, C8, C9, C12): the lowest group fastest at every measured count, the
// next within `next_tolerance` of it, `used` within its budget at every measured count up to
// `used_up_to`, and (with `rapid_from` > 0) each group losing kRapid between the first count
// >= rapid_from and the last measured.
ClaimVerdict group_claim(const Measurements& m, ClaimVerdict c, const std::string& subsystem,
                         const std::vector<std::string>& levels, double next_tolerance,
                         const std::string& used, int used_up_to, int rapid_from = 0) {
  std::vector<std::string> names;
  for (const std::string& l : levels) names.push_back(subsystem + "." + l);
  const std::string low = names[0], next = names[1], top = subsystem + "." + used;
  const std::vector<int> counts = common_counts(m, {low, next}, 1, 1 << 20);
  std::vector<int> top_counts;
  for (int l : m.light_counts(top, LightKind::kDynamic)) {
    if (l <= used_up_to) top_counts.push_back(l);
  }
  if (counts.empty() || top_counts.empty()) {
    return missing(c, subsystem + " groups (" + low + ", " + next + ", " + top +
                          " up to " + std::to_string(used_up_to) + " lights)");
  }
  bool low_fastest = true, next_close = true, top_fits = true, rapid = true;
  std::string detail;
  for (int l : counts) {
    const double lo = *fps_at(m, low, l);
    for (const std::string& v : names) {
      const auto f = fps_at(m, v, l);
      if (v != low && f && *f > lo) low_fastest = false;
    }
    const double nx = *fps_at(m, next, l);
    if (nx < (1 - next_tolerance) * lo) next_close = false;
  }
  for (int l : top_counts) top_fits = top_fits && meets_budget(m, top, l);
  if (rapid_from > 0) {
    for (const std::string& v : {low, next}) {
      std::vector<int> tail;
      for (int l : m.light_counts(v, LightKind::kDynamic)) {
        if (l >= rapid_from) tail.push_back(l);
      }
      if (tail.size() < 2) {
        return missing(c, v + " at two counts from " + std::to_string(rapid_from) + " lights");
      }
      rapid = rapid && *fps_at(m, v, tail.back()) <= (1 - kRapid) * *fps_at(m, v, tail.front());
    }
  }
  judge(c, low_fastest && next_close && top_fits && rapid);
  detail = fps_list(m, low, counts) + "; " + fps_list(m, next, counts) + "; " +
           fps_list(m, top, top_counts) + (low_fastest ? "; lowest fastest" : "; lowest NOT fastest") +
           (next_close ? "; next close" : "; next NOT close") +
           (top_fits ? "; " + used + " within budget" : "; " + used + " over budget") +
           (rapid_from > 0 ? (rapid ? "; rapid decrease" : "; no rapid decrease") : "");
  c.measured = detail;
  return c;
}

// Objects (physics) or particles: points of `variant` by quantity.
std::optional<double> ms_at(const Measurements& m, const std::string& variant,
                            const std::string& quantity, long long q) {
  for (const MeasuredPoint& p : m.by_quantity(variant, quantity)) {
    const long long at = quantity == "objects" ? p.objects : p.particles;
    if (at == q) return p.frame_ms;
  }
  return std::nullopt;
}

// very_high costs more than high at every count both were measured at.
bool very_high_costs_more(const Measurements& m, const std::string& high,
                          const std::string& very_high, const std::string& quantity,
                          int* compared, std::string* detail) {
  bool more = true;
  for (const MeasuredPoint& p : m.by_quantity(high, quantity)) {
    const long long q = quantity == "objects" ? p.objects : p.particles;
    const auto vh = ms_at(m, very_high, quantity, q);
    if (!vh) continue;
    ++*compared;
    more = more && *vh > p.frame_ms;
    *detail += " " + std::to_string(q) + ": " + num(p.frame_ms, "%.2f") + " vs " +
               num(*vh, "%.2f") + " ms;";
  }
  return more;
}

ClaimVerdict c10(const Measurements& m) {
  ClaimVerdict c = start(
      "C10", "Physics, 25-125 interacting objects: multithreaded SIMD CPU code can beat the GPU "
      "path; Very High costs proportionally more.",
      "Fig 4.13",
      "some CPU level faster than the same level on the GPU at a measured count of 25-125 "
      "objects, and very_high slower than high (each device) at every count both were measured");
  bool cpu_beats = false;
  int pairs = 0;
  std::string detail;
  for (const char* level : {"off", "low", "high", "very_high"}) {
    const std::string cpu = std::string("physics.cpu.") + level;
    const std::string gpu = std::string("physics.gpu.") + level;
    for (const MeasuredPoint& p : m.by_quantity(cpu, "objects")) {
      if (p.objects < 25 || p.objects > 125) continue;
      const auto g = ms_at(m, gpu, "objects", p.objects);
      if (!g) continue;
      ++pairs;
      if (p.frame_ms < *g) cpu_beats = true;
    }
  }
  int compared = 0;
  bool more = true;
  for (const char* device : {"cpu", "gpu"}) {
    const std::string d = std::string("physics.") + device + ".";
    more = very_high_costs_more(m, d + "high", d + "very_high", "objects", &compared, &detail) &&
           more;
  }
  if (pairs == 0 || compared == 0) {
    return missing(c, "physics levels on both devices at 25-125 objects");
  }
  judge(c, cpu_beats && more);
  c.measured = std::string(cpu_beats ? "a CPU level beats the GPU" : "the GPU is faster at every "
                                                                     "level") +
               "; high vs very_high:" + detail;
  return c;
}

ClaimVerdict c11(const Measurements& m) {
  ClaimVerdict c = start(
      "C11", "Particles: High fits 1500-7500 particles; Very High costs proportionally more.",
      "Fig 4.14",
      "high (each device) within its budget at every measured count of 1500-7500 particles, and "
      "very_high slower than high at every count both were measured");
  int in_range = 0, compared = 0;
  bool fits = true, more = true;
  std::string detail;
  for (const char* device : {"cpu", "gpu"}) {
    const std::string d = std::string("particles.") + device + ".";
    for (const MeasuredPoint& p : m.by_quantity(d + "high", "particles")) {
      if (p.particles < 1500 || p.particles > 7500) continue;
      ++in_range;
      fits = fits && p.frame_ms <= 1000.0 / p.budget_fps;
    }
    more = very_high_costs_more(m, d + "high", d + "very_high", "particles", &compared, &detail) &&
           more;
  }
  if (in_range == 0 || compared == 0) {
    return missing(c, "particles high and very_high at 1500-7500 particles");
  }
  judge(c, fits && more);
  c.measured = std::string(fits ? "high within budget over 1500-7500" : "high over budget") +
               "; high vs very_high:" + detail;
  return c;
}

ClaimVerdict c13() {
  ClaimVerdict c = start("C13", "Perception: 60 and 200 FPS look alike; below 30 FPS slowdowns "
                         "are noticed.",
                         "-",
                         "a statement about human perception: no frame time can confirm or refute "
                         "it; the report uses it as the selector's smoothness threshold (30 FPS)");
  c.verdict = Verdict::kNotMeasurable;
  c.measured = "not measurable by a machine";
  return c;
}

}  // namespace

std::vector<ClaimVerdict> evaluate_claims(const Measurements& m,
                                          const std::vector<AccuracySubsystem>& accuracy) {
  std::vector<ClaimVerdict> out = {c1(m), c2(m), c3(m), c4(m, accuracy), c5(m), c6(m)};
  out.push_back(group_claim(
      m,
      start("C7", "Shader groups: Low fastest; Medium only slightly slower; High fine for 1-8 "
            "lights, used up to 14; Very High similar, used below 8 lights; all fall fast from 9 "
            "to 16 lights.",
            "Figs 4.7, 4.8",
            "shading.low fastest at every measured light count, medium within 20% of low, high "
            "within its budget at every measured count <= 14, and low and medium each losing 30% "
            "from 9 lights to the most measured"),
      "shading", {"low", "medium", "high", "very_high"}, kSlightly, "high", 14, 9));
  out.push_back(group_claim(
      m,
      start("C8", "Local illumination High only slightly slower than Low; High used up to 50 "
            "lights; rapid decrease from 55 to 65 lights.",
            "Figs 4.9, 4.10",
            "illumination.low fastest, high within 20% of low at every measured count, high within "
            "its budget at every measured count <= 50, and each losing 30% from 55 lights to the "
            "most measured"),
      "illumination", {"low", "high"}, kSlightly, "high", 50, 55));
  out.push_back(group_claim(
      m,
      start("C9", "Reflection Medium (CPU cube map) close to Low (GPU env map); High used for 7 "
            "lights or fewer.",
            "Figs 4.11, 4.12",
            "reflection.low fastest, medium within 20% of low at every measured count, high within "
            "its budget at every measured count <= 7"),
      "reflection", {"low", "medium", "high"}, kSlightly, "high", 7));
  out.push_back(c10(m));
  out.push_back(c11(m));
  out.push_back(group_claim(
      m,
      start("C12", "Post-processing, 5-25 lights: Low fastest; Medium somewhat slower; High used "
            "for 15 lights or fewer.",
            "Fig 4.15",
            "post.low fastest, medium within 40% of low at every measured count, high within its "
            "budget at every measured count <= 15"),
      "post", {"low", "medium", "high"}, kSomewhat, "high", 15));
  out.push_back(c13());
  return out;
}

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::kHolds:
      return "holds";
    case Verdict::kDoesNotHold:
      return "does not hold";
    case Verdict::kNotMeasurable:
      break;
  }
  return "not measurable here";
}

}  // namespace frameplan::validate
