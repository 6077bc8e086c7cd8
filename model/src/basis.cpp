#include "frameplan/model/basis.h"

#include <cmath>
#include <stdexcept>

namespace frameplan::model {
namespace {

constexpr const char* kFeatureNames[kFeatureCount] = {
    "lights", "static_lights", "dynamic_lights", "polygons", "objects", "particles",
    "pixels", "scene_lights",  "silhouette",     "serial",   "parallel",
    "volume_triangles", "raster_triangles", "visible_triangles",
    "object_pixels", "volume_pixels", "volume_span", "grid_buckets", "bucket_load",
    "vertices", "visible_volume_triangles", "object_fill", "cube_triangles", "cube_texels",
    "edge_pixels", "silhouette_edges", "volume_side_span",
    "cube_edge_texels", "side_length"};

std::string feature_list() {
  std::string s;
  for (int i = 0; i < kFeatureCount; ++i) s += std::string(i == 0 ? "" : ", ") + kFeatureNames[i];
  return s;
}

}  // namespace

const char* feature_name(Feature f) { return kFeatureNames[static_cast<int>(f)]; }

double BasisTerm::evaluate(const Observation& x) const {
  double v = 1;
  for (const Factor& f : factors) {
    const double base = x[f.feature];
    for (int e = 0; e < f.exponent; ++e) v *= base;
  }
  return v;
}

BasisTerm parse_basis_term(const std::string& text) {
  BasisTerm term;
  term.name = text;
  if (text == "1") return term;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t star = text.find('*', start);
    const std::string part =
        text.substr(start, star == std::string::npos ? std::string::npos : star - start);
    std::string feature = part;
    int exponent = 1;
    const std::size_t caret = part.find('^');
    if (caret != std::string::npos) {
      feature = part.substr(0, caret);
      const std::string e = part.substr(caret + 1);
      if (e.empty() || e.find_first_not_of("0123456789") != std::string::npos || e.size() > 1 ||
          e == "0") {
        throw std::invalid_argument("basis term \"" + text + "\": exponent \"" + e +
                                    "\": expected a whole number from 1 to 9");
      }
      exponent = e[0] - '0';
    }
    bool found = false;
    for (int i = 0; i < kFeatureCount; ++i) {
      if (feature == kFeatureNames[i]) {
        term.factors.push_back({static_cast<Feature>(i), exponent});
        found = true;
      }
    }
    if (!found) {
      throw std::invalid_argument("basis term \"" + text + "\": unknown feature \"" + feature +
                                  "\"; expected 1 or products of " + feature_list() +
                                  " (with optional ^n)");
    }
    if (star == std::string::npos) break;
    start = star + 1;
  }
  return term;
}

}  // namespace frameplan::model
