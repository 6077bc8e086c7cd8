#include "frameplan/model/model_forms.h"

namespace frameplan::model {
namespace {

ModelForm form(const std::string& name, std::initializer_list<const char*> terms,
               const std::string& rationale) {
  ModelForm f;
  f.name = name;
  f.rationale = rationale;
  for (const char* t : terms) f.terms.push_back(parse_basis_term(t));
  return f;
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

}  // namespace

std::vector<ModelForm> candidate_forms(const std::string& variant) {
  if (variant == "frame.base") {
    return {
        form("passes", {"1", "polygons", "pixels", "lights*polygons", "lights*pixels"},
             "ambient pass plus one additive pass per light over geometry and screen"),
        form("fill-bound", {"1", "pixels", "lights*pixels"}, "fragment work dominates"),
        form("passes+overhead",
             {"1", "polygons", "pixels", "lights", "lights*polygons", "lights*pixels"},
             "with a fixed cost per light pass"),
    };
  }
  if (variant == "shadows.shadow_map") {
    return {
        form("cube maps", {"1", "lights", "lights*polygons", "lights*pixels"},
             "six faces of casters and fixed texels per light, lookups per lit pixel"),
        form("casters only", {"1", "lights", "lights*polygons"},
             "map rendering dominates, lookups negligible"),
        form("texels only", {"1", "lights", "lights*pixels"}, "map clears and lookups"),
    };
  }
  if (variant == "shadows.octree_sse") {
    return {
        form("volumes+overhead", {"1", "lights", "lights*polygons", "lights*pixels"},
             "per light: a fixed pass cost, silhouettes over the mesh's edges, stencil fill"),
        form("kept static volumes", {"1", "lights", "dynamic_lights*polygons", "lights*pixels"},
             "volumes of static lights are kept: silhouettes only for dynamic lights, fill "
             "and a fixed pass cost for every light"),
        form("kept static volumes, static fill",
             {"1", "lights", "dynamic_lights*polygons", "static_lights*polygons", "lights*pixels"},
             "as kept static volumes, with the kept volumes' redraw per static light"),
        form("volumes", {"1", "lights*polygons", "lights*pixels"},
             "per light: silhouettes over the mesh's edges and stencil fill of the volumes"),
    };
  }
  if (starts_with(variant, "shadows.")) {
    return {
        form("volumes", {"1", "lights*polygons", "lights*pixels"},
             "per light: silhouettes over the mesh's edges and stencil fill of the volumes"),
        form("volumes+overhead", {"1", "lights", "lights*polygons", "lights*pixels"},
             "with a fixed cost per light"),
        form("fill only", {"1", "lights*pixels"}, "precomputed volumes: only the fill remains"),
    };
  }
  if (starts_with(variant, "physics.")) {
    return {
        form("bodies+contacts", {"1", "objects", "objects^2"},
             "integration per body, contact pairs growing with density"),
        form("bodies", {"1", "objects"}, "integration dominates"),
    };
  }
  if (starts_with(variant, "particles.")) {
    return {
        form("per particle", {"1", "particles"}, "update and draw per live particle"),
        form("per particle+fill", {"1", "particles", "pixels"}, "with screen-space blending"),
    };
  }
  return {
      form("screen+lights", {"1", "pixels", "lights*pixels", "polygons"},
           "screen passes, per-light shading, geometry passes"),
      form("screen", {"1", "pixels"}, "screen-space passes only"),
      form("screen+lights only", {"1", "pixels", "lights*pixels"}, "no geometry-bound pass"),
  };
}

}  // namespace frameplan::model
