#include "frameplan/model/composition.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "frameplan/model/work_features.h"
#include "frameplan/scene/catalog.h"
#include "frameplan/scene/features.h"

namespace frameplan::model {
namespace {

Observation observation_of_spec(const scene::SceneSpec& spec) {
  const scene::Features f = scene::features(spec);
  return scene_observation(f.static_lights, f.dynamic_lights, f.polygons, f.objects, f.particles,
                           f.pixels, f.mesh, layout_work(f));
}

// Highest first, among the subsystem's variants that have a model.
std::vector<std::string> modelled_variants(const ModelsFile& models, scene::Subsystem s) {
  std::vector<std::pair<int, std::string>> ranked;
  for (std::string_view id : scene::variant_ids(s)) {
    const std::string full = scene::qualified_name(s, id);
    if (models.variants.count(full) != 0 && models.variants.at(full).fit.usable()) {
      ranked.push_back({*scene::quality_rank(s, id), std::string(id)});
    }
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::string> out;
  for (auto& r : ranked) out.push_back(r.second);
  return out;
}

}  // namespace

std::string Scaling::validate() const {
  if (!(gpu_speed > 0) || !std::isfinite(gpu_speed)) return "--gpu-speed must be positive";
  if (!(cpu_speed > 0) || !std::isfinite(cpu_speed)) return "--cpu-speed must be positive";
  return "";
}

bool is_cpu_side(const std::string& variant) {
  return variant.rfind("physics.cpu.", 0) == 0 || variant.rfind("particles.cpu.", 0) == 0 ||
         variant == "reflection.medium";
}

FramePrediction predict_frame(const ModelsFile& models, const scene::SceneSpec& spec,
                              const std::map<scene::Subsystem, std::string>& chosen,
                              Composition composition, const Scaling& scaling) {
  FramePrediction out;
  const Observation x = observation_of_spec(spec);
  std::vector<std::string> variants = {"frame.base"};
  for (const auto& [s, choice] : spec.effects) {
    auto it = chosen.find(s);
    std::string id = it != chosen.end() ? it->second : (choice.automatic ? "" : choice.variant);
    if (id.empty()) continue;  // auto without a choice: not counted
    variants.push_back(scene::qualified_name(s, id));
  }
  // Illumination low shades only the most important lights, for every part of the frame
  // (work_features.h).
  const bool illumination_low =
      std::find(variants.begin(), variants.end(), "illumination.low") != variants.end();
  double gpu = 0, cpu = 0, var_gpu = 0, var_cpu = 0;
  // Increments were fitted over the base frame's prediction (models_file.h): their
  // residual scatter is relative to the whole frame, so they see the base as offset.
  // A variant whose passes do some of the base's work instead (replaces_base) takes that
  // work out of the frame's base part; each increment's offset is the base it was fitted
  // over.
  const VariantModel* base_model = nullptr;
  if (auto b = models.variants.find("frame.base");
      b != models.variants.end() && b->second.fit.usable()) {
    base_model = &b->second;
  }
  const Observation base_x = part_observation(x, "frame.base", illumination_low);
  const double whole_base_ms = base_model == nullptr ? 0.0 : predict(base_model->fit, base_x).frame_ms;
  auto base_without = [&](std::span<const std::string> terms) {
    if (base_model == nullptr) return 0.0;
    if (terms.empty()) return whole_base_ms;
    return predict(without_terms(base_model->fit, terms), base_x).frame_ms;
  };
  std::vector<std::string> replaced;
  for (const std::string& v : variants) {
    auto it = models.variants.find(v);
    if (it == models.variants.end() || !it->second.fit.usable()) continue;
    for (const std::string& t : it->second.replaces_base) {
      if (std::find(replaced.begin(), replaced.end(), t) == replaced.end()) replaced.push_back(t);
    }
  }
  for (const std::string& v : variants) {
    PartPrediction part;
    part.variant = v;
    part.cpu_side = is_cpu_side(v);
    auto it = models.variants.find(v);
    if (it == models.variants.end() || !it->second.fit.usable()) {
      out.unmodelled.push_back(v);
      out.parts.push_back(part);
      continue;
    }
    part.modelled = true;
    Observation part_x = part_observation(x, v, illumination_low);
    if (it->second.on_base) part_x.offset_ms = base_without(it->second.replaces_base);
    Prediction p = v == "frame.base" && !replaced.empty()
                       ? predict(without_terms(it->second.fit, replaced), part_x)
                       : predict(it->second.fit, part_x);
    // No part is surer than its fit was on configurations it had not seen: its half-width
    // is at least the 90th percentile of its held-out relative errors (0.84 of the larger
    // p95 of the two hold-outs, as for normal errors) times the frame those errors are
    // relative to (for an increment, the composed frame). The calibrated covariance
    // interval can be narrower, even zero, for an increment whose base's interval already
    // covered its held-out frames.
    // Beyond the rows it was fitted on it is surer still less: each doubling of a term past
    // its fitted range (extrapolation_doublings) adds the half-width once more. The
    // hold-outs left out one light count or one mesh inside the grid; nothing measured how
    // fast the error grows outside it, and a linear form's error grows with the distance.
    {
      const VariantModel& m = it->second;
      double p95 = 0;
      if (m.cv_lights.predictions > 0) p95 = std::max(p95, m.cv_lights.p95_abs_rel_error);
      if (m.cv_meshes.predictions > 0) p95 = std::max(p95, m.cv_meshes.p95_abs_rel_error);
      const double relative_to = p.frame_ms + (m.on_base ? part_x.offset_ms : 0.0);
      const double floor_half = 0.84 * p95 * relative_to;
      const double half = std::max(p.high_ms - p.frame_ms, floor_half) *
                          (1 + extrapolation_doublings(it->second.fit, part_x));
      if (p.high_ms - p.frame_ms < half) {
        p.high_ms = p.frame_ms + half;
        p.low_ms = std::max(0.0, p.frame_ms - half);
      }
    }
    const double speed = part.cpu_side ? scaling.cpu_speed : scaling.gpu_speed;
    p.frame_ms /= speed;
    p.low_ms /= speed;
    p.high_ms /= speed;
    part.cost = p;
    // The part's interval is symmetric before its low end is clipped at 0 ms: its
    // half-width is high - centre (half of high - low would shrink it when clipped).
    const double half = p.high_ms - p.frame_ms;
    (part.cpu_side ? cpu : gpu) += p.frame_ms;
    (part.cpu_side ? var_cpu : var_gpu) += half * half;
    out.parts.push_back(part);
  }
  if (composition == Composition::kSum) {
    out.frame_ms = gpu + cpu;
    const double half = std::sqrt(var_gpu + var_cpu);
    out.low_ms = std::max(0.0, out.frame_ms - half);
    out.high_ms = out.frame_ms + half;
  } else {
    const bool gpu_bound = gpu >= cpu;
    out.frame_ms = std::max(gpu, cpu);
    const double half = std::sqrt(gpu_bound ? var_gpu : var_cpu);
    out.low_ms = std::max(0.0, out.frame_ms - half);
    out.high_ms = out.frame_ms + half;
  }
  out.fps = out.frame_ms > 0 ? 1000.0 / out.frame_ms : 0;
  return out;
}

namespace {

std::vector<Remedy> remedies(const ModelsFile& models, const scene::SceneSpec& spec,
                             const std::map<scene::Subsystem, std::string>& chosen, const Plan& plan,
                             Composition composition, const Scaling& scaling) {
  std::vector<Remedy> out;
  if (plan.frame.frame_ms <= plan.budget_ms || !plan.frame.unmodelled.empty()) return out;
  const auto frame_of = [&](const scene::SceneSpec& s, const std::map<scene::Subsystem, std::string>& v,
                            const Scaling& sc) { return predict_frame(models, s, v, composition, sc); };
  const auto fits = [&](const FramePrediction& p) { return p.unmodelled.empty() && p.frame_ms <= plan.budget_ms; };
  // The largest resolution of the same aspect: the frame grows with the pixels.
  {
    const auto at = [&](double f) {
      scene::SceneSpec s = spec;
      s.width = std::max(1, static_cast<int>(std::lround(spec.width * f)));
      s.height = std::max(1, static_cast<int>(std::lround(spec.height * f)));
      return s;
    };
    if (fits(frame_of(at(0.02), chosen, scaling))) {
      double yes = 0.02, no = 1.0;
      for (int i = 0; i < 40; ++i) {
        const double mid = 0.5 * (yes + no);
        (fits(frame_of(at(mid), chosen, scaling)) ? yes : no) = mid;
      }
      const scene::SceneSpec s = at(yes);
      out.push_back({"resolution", std::to_string(s.width) + "x" + std::to_string(s.height), frame_of(s, chosen, scaling)});
    }
  }
  // Subsystems off, the costliest part first, until the frame fits.
  {
    std::vector<std::pair<double, scene::Subsystem>> parts;
    for (const PartPrediction& p : plan.frame.parts) {
      if (p.variant == "frame.base") continue;
      for (const auto& [s, c] : spec.effects) {
        (void)c;
        if (p.variant.rfind(std::string(scene::subsystem_name(s)) + ".", 0) == 0) parts.push_back({p.cost.frame_ms, s});
      }
    }
    std::sort(parts.begin(), parts.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    scene::SceneSpec s = spec;
    std::map<scene::Subsystem, std::string> v = chosen;
    std::string off;
    bool found = false;
    for (const auto& [ms, sub] : parts) {
      s.effects.erase(sub);
      v.erase(sub);
      off += (off.empty() ? "" : ", ") + std::string(scene::subsystem_name(sub)) + " off";
      const FramePrediction p = frame_of(s, v, scaling);
      if (fits(p)) {
        out.push_back({"subsystems off", off, p});
        found = true;
        break;
      }
    }
    // Every subsystem off and the bare frame still misses: with fewer lights too.
    int& lights = spec.dynamic_lights == 0 && spec.static_lights > 0 ? s.static_lights : s.dynamic_lights;
    const int now = lights;
    if (!found && !parts.empty() && now > 0) {
      lights = 0;
      if (fits(frame_of(s, v, scaling))) {
        int yes = 0, no = now;
        while (no - yes > 1) {
          const int mid = yes + (no - yes) / 2;
          lights = mid;
          (fits(frame_of(s, v, scaling)) ? yes : no) = mid;
        }
        lights = yes;
        out.push_back({"subsystems off", off + " and at most " + std::to_string(yes) + " lights",
                       frame_of(s, v, scaling)});
      }
    }
  }
  // The most lights, objects or particles that fit.
  const bool static_only = spec.dynamic_lights == 0 && spec.static_lights > 0;
  const auto count = [&](const char* kind, int now, auto set) {
    if (now <= 0) return;
    scene::SceneSpec s = spec;
    set(s, 0);
    if (!fits(frame_of(s, chosen, scaling))) return;
    int yes = 0, no = now;
    while (no - yes > 1) {
      const int mid = yes + (no - yes) / 2;
      set(s, mid);
      (fits(frame_of(s, chosen, scaling)) ? yes : no) = mid;
    }
    set(s, yes);
    out.push_back({kind, "at most " + std::to_string(yes) + " (now " + std::to_string(now) + ")", frame_of(s, chosen, scaling)});
  };
  count("lights", static_only ? spec.static_lights : spec.dynamic_lights, [&](scene::SceneSpec& s, int n) {
    (static_only ? s.static_lights : s.dynamic_lights) = n;
  });
  count("objects", spec.objects, [](scene::SceneSpec& s, int n) { s.objects = n; });
  count("particles", spec.particles, [](scene::SceneSpec& s, int n) { s.particles = n; });
  // A faster GPU side or CPU side: the frame is the sum (or the larger) of the two.
  for (const bool gpu : {true, false}) {
    double lo = 1, hi = 1;
    const auto with = [&](double f) {
      Scaling sc = scaling;
      (gpu ? sc.gpu_speed : sc.cpu_speed) *= f;
      return sc;
    };
    while (hi < 1e4 && !fits(frame_of(spec, chosen, with(hi)))) {
      lo = hi;
      hi *= 2;
    }
    if (!fits(frame_of(spec, chosen, with(hi)))) continue;
    for (int i = 0; i < 40; ++i) {
      const double mid = 0.5 * (lo + hi);
      (fits(frame_of(spec, chosen, with(mid))) ? hi : lo) = mid;
    }
    char text[64];
    std::snprintf(text, sizeof text, "%.2fx faster", hi);
    out.push_back({gpu ? "gpu speed" : "cpu speed", text, frame_of(spec, chosen, with(hi))});
  }
  return out;
}

}  // namespace

Plan plan_frame(const ModelsFile& models, const scene::SceneSpec& spec, double target_fps,
                Composition composition, const Scaling& scaling) {
  Plan plan;
  plan.target_fps = target_fps;
  plan.budget_ms = 1000.0 / target_fps;
  std::map<scene::Subsystem, std::string> chosen;
  // Start every auto subsystem at its lowest modelled variant.
  for (const auto& [s, choice] : spec.effects) {
    if (!choice.automatic) continue;
    const auto options = modelled_variants(models, s);
    if (!options.empty()) chosen[s] = options.back();
  }
  for (const auto& [s, choice] : spec.effects) {
    SubsystemPlan sp{s, choice.variant, false, !choice.automatic};
    if (choice.automatic) {
      const auto options = modelled_variants(models, s);
      for (const std::string& v : options) {  // highest first
        std::map<scene::Subsystem, std::string> trial = chosen;
        trial[s] = v;
        if (predict_frame(models, spec, trial, composition, scaling).frame_ms <= plan.budget_ms) {
          sp.variant = v;
          sp.fits = true;
          break;
        }
      }
      if (!sp.fits && !options.empty()) sp.variant = options.back();
      if (!sp.variant.empty()) chosen[s] = sp.variant;
    }
    plan.subsystems.push_back(sp);
  }
  plan.frame = predict_frame(models, spec, chosen, composition, scaling);

  // Capacity under each modelled variant of each subsystem the spec calls for (the others
  // as planned): the most lights, objects and particles that still fit. Every cost grows
  // with these counts (non-negative terms), so doubling then bisection finds the largest,
  // with one exception: one object past 2^k (k >= 9) doubles the GPU physics world's grid
  // table and its step gets cheaper (work_features.h gpu_grid_buckets), so the frame's
  // cost only grows within each (2^k, 2^(k+1)] and each later range's first count is tried
  // too (`table_steps`).
  const bool static_only = spec.dynamic_lights == 0 && spec.static_lights > 0;
  auto largest = [&](const std::map<scene::Subsystem, std::string>& variants, auto set_count,
                     long long cap, bool table_steps = false) -> long long {
    auto fits = [&](long long n) {
      scene::SceneSpec trial = spec;
      set_count(trial, n);
      return predict_frame(models, trial, variants, composition, scaling).frame_ms <=
             plan.budget_ms;
    };
    if (!fits(0)) return -1;
    long long lo = 0, hi = 1;
    while (hi < cap && fits(hi)) {
      lo = hi;
      hi = std::min(cap, hi * 2);
    }
    if (hi == cap && fits(cap)) return cap;
    auto bisect = [&](long long yes, long long no) {
      while (no - yes > 1) {
        const long long mid = yes + (no - yes) / 2;
        (fits(mid) ? yes : no) = mid;
      }
      return yes;
    };
    long long best = bisect(lo, hi);
    if (!table_steps) return best;
    for (long long p = gpu_grid_buckets(0) / 2; p < cap; p *= 2) {  // the range (p, 2p]
      if (p + 1 <= best || !fits(p + 1)) continue;
      const long long end = std::min(cap, 2 * p);
      best = fits(end) ? end : bisect(p + 1, end);
    }
    return best;
  };
  auto gpu_physics = [](const std::map<scene::Subsystem, std::string>& variants) {
    const auto it = variants.find(scene::Subsystem::kPhysics);
    return it != variants.end() && it->second.rfind("gpu.", 0) == 0;
  };
  auto add_limits = [&](const std::string& label,
                        const std::map<scene::Subsystem, std::string>& variants) {
    auto limit = [&](const char* quantity, long long value, long long cap) {
      plan.limits.push_back({label, quantity, value, value == cap});
    };
    limit("lights",
          largest(
              variants,
              [&](scene::SceneSpec& t, long long n) {
                (static_only ? t.static_lights : t.dynamic_lights) = static_cast<int>(n);
              },
              scene::kMaxLights),
          scene::kMaxLights);
    limit("objects",
          largest(
              variants, [](scene::SceneSpec& t, long long n) { t.objects = static_cast<int>(n); },
              scene::kMaxObjects, gpu_physics(variants)),
          scene::kMaxObjects);
    limit("particles",
          largest(
              variants, [](scene::SceneSpec& t, long long n) { t.particles = static_cast<int>(n); },
              scene::kMaxParticles),
          scene::kMaxParticles);
  };
  plan.remedies = remedies(models, spec, chosen, plan, composition, scaling);
  if (spec.effects.empty()) add_limits("frame.base", chosen);
  for (const auto& [s, choice] : spec.effects) {
    std::vector<std::string> options =
        choice.automatic ? modelled_variants(models, s) : std::vector<std::string>{choice.variant};
    for (const std::string& v : options) {
      std::map<scene::Subsystem, std::string> variants = chosen;
      variants[s] = v;
      add_limits(scene::qualified_name(s, v), variants);
    }
  }
  return plan;
}

}  // namespace frameplan::model
