#include "frameplan/scene/mesh_properties.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "frameplan/scene/features.h"
#include "frameplan/scene/scene_json.h"
#include "frameplan/scene/scene_spec.h"

namespace frameplan::scene {
namespace {

constexpr double kPi = 3.14159265358979323846;

using Vec = std::array<double, 3>;

Vec sub(const Vec& a, const Vec& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The probability that a directional light uniform over the sphere lights exactly one of
// two faces: angle(n0, n1) / pi; a zero-area face is never lit, so then 1/2 (or 0 for two).
double disagree(const Vec& n0, const Vec& n1) {
  const double l0 = std::sqrt(dot(n0, n0)), l1 = std::sqrt(dot(n1, n1));
  if (!(l0 > 0) && !(l1 > 0)) return 0.0;
  if (!(l0 > 0) || !(l1 > 0)) return 0.5;
  const double c = std::clamp(dot(n0, n1) / (l0 * l1), -1.0, 1.0);
  return std::acos(c) / kPi;
}

// The mean share of the bounding disc (radius half the bounding-box diagonal, about the
// box's centre: how the renderer fits a mesh to its object radius) that the mesh's
// orthographic silhouette covers, seen from `elevation_sine` above the horizon, over
// kYaws yaws (the objects' yaws are random). Each view is rasterized at cell centres on a
// kCells x kCells grid over the disc's square. For a cube and a flat quad it is within 0.5%
// of the exact mean (tests/model/mesh_features_test.cpp).
double projected_share(const std::vector<Vec>& positions,
                       const std::vector<std::array<std::int64_t, 3>>& triangles,
                       double elevation_sine) {
  constexpr int kYaws = 24, kCells = 192;
  if (positions.empty() || triangles.empty()) return 0;
  Vec lo = positions[0], hi = positions[0];
  for (const Vec& v : positions) {
    for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], v[i]), hi[i] = std::max(hi[i], v[i]);
  }
  const Vec centre = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
  const Vec extent = sub(hi, lo);
  const double radius = 0.5 * std::sqrt(dot(extent, extent));
  if (!(radius > 0) || !std::isfinite(radius)) return 0;  // no extent, or past a double's
  const double cell = 2 * radius / kCells;
  const double cos_e = std::sqrt(std::max(0.0, 1 - elevation_sine * elevation_sine));
  std::vector<unsigned char> covered(static_cast<std::size_t>(kCells) * kCells);
  std::vector<std::array<double, 2>> projected(positions.size());
  double share = 0;
  for (int k = 0; k < kYaws; ++k) {
    const double yaw = 2 * kPi * (k + 0.5) / kYaws;
    const Vec towards = {cos_e * std::cos(yaw), elevation_sine, cos_e * std::sin(yaw)};
    Vec u = cross(towards, Vec{0, 1, 0});
    const double ul = std::sqrt(dot(u, u));
    u = {u[0] / ul, u[1] / ul, u[2] / ul};
    const Vec v = cross(u, towards);
    for (std::size_t i = 0; i < positions.size(); ++i) {
      const Vec d = sub(positions[i], centre);
      projected[i] = {(dot(d, u) + radius) / cell, (dot(d, v) + radius) / cell};
    }
    std::fill(covered.begin(), covered.end(), 0);
    for (const auto& t : triangles) {
      const auto& a = projected[static_cast<std::size_t>(t[0])];
      const auto& b = projected[static_cast<std::size_t>(t[1])];
      const auto& c = projected[static_cast<std::size_t>(t[2])];
      const double area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
      if (area == 0) continue;  // edge-on: covers no cell centre
      const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a[0], b[0], c[0]}))));
      const int x1 =
          std::min(kCells - 1, static_cast<int>(std::ceil(std::max({a[0], b[0], c[0]}))));
      const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a[1], b[1], c[1]}))));
      const int y1 =
          std::min(kCells - 1, static_cast<int>(std::ceil(std::max({a[1], b[1], c[1]}))));
      const double sign = area > 0 ? 1 : -1;
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
          const double px = x + 0.5, py = y + 0.5;
          const double w0 = sign * ((b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0]));
          const double w1 = sign * ((c[0] - b[0]) * (py - b[1]) - (c[1] - b[1]) * (px - b[0]));
          const double w2 = sign * ((a[0] - c[0]) * (py - c[1]) - (a[1] - c[1]) * (px - c[0]));
          if (w0 >= 0 && w1 >= 0 && w2 >= 0) {
            covered[static_cast<std::size_t>(y) * kCells + x] = 1;
          }
        }
      }
    }
    double n = 0;
    for (unsigned char c : covered) n += c;
    share += n * cell * cell / (kPi * radius * radius);
  }
  return share / kYaws;
}

}  // namespace

// Recomputed from the real meshes by tests/render/mesh_properties_test.cpp (which prints
// the entries it expects when one is off).
const std::array<BuiltinMeshProperties, 4>& builtin_mesh_properties() {
  static const std::array<BuiltinMeshProperties, 4> kTable = {{
      {"tiger", {599, 337, 935, 73, false, 94.90, 1431.61, 599.0, 0.1519, 363, 9.065}},
      {"car", {1628, 816, 2442, 0, true, 94.80, 1817.59, 814.0, 0.2072, 912, 5.607}},
      {"shapes", {4136, 2070, 6204, 0, true, 175.68, 4487.37, 2068.0, 0.2086, 2464, 7.867}},
      {"battleship", {9664, 4834, 14496, 0, true, 376.64, 10417.27, 4832.0, 0.0906, 5800, 6.497}},
  }};
  return kTable;
}

const MeshProperties* find_builtin_mesh_properties(const std::string& name) {
  for (const BuiltinMeshProperties& b : builtin_mesh_properties()) {
    if (name == b.name) return &b.properties;
  }
  return nullptr;
}

std::int64_t shaded_vertex_count(const std::vector<std::array<std::int64_t, 3>>& triangles) {
  constexpr std::size_t kRun = 1023;  // Mesa's SEGMENT_SIZE 1024, trimmed to whole triangles
  constexpr std::size_t kSlots = 256;  // its MAP_SIZE
  std::array<std::int64_t, kSlots> slot{};
  std::int64_t shaded = 0;
  const std::size_t indices = 3 * triangles.size();
  for (std::size_t i = 0; i < indices; ++i) {
    if (i % kRun == 0) slot.fill(-1);
    const std::int64_t index = triangles[i / 3][i % 3];
    std::int64_t& s = slot[static_cast<std::size_t>(index) % kSlots];
    if (s != index) {
      s = index;
      ++shaded;
    }
  }
  return shaded;
}

std::array<double, 2> builtin_shaded_per_face() {
  std::array<double, 2> range{1e300, 0};
  for (const BuiltinMeshProperties& b : builtin_mesh_properties()) {
    const double per = b.properties.shaded_vertices / static_cast<double>(b.properties.faces);
    range[0] = std::min(range[0], per);
    range[1] = std::max(range[1], per);
  }
  return range;
}

bool shades_past_builtins(const MeshProperties& mesh) {
  return mesh.faces > 0 && mesh.shaded_vertices > 1.5 * builtin_shaded_per_face()[1] *
                                                      static_cast<double>(mesh.faces);
}

MeshProperties mesh_properties(const std::vector<Vec>& positions,
                               const std::vector<std::array<std::int64_t, 3>>& triangles) {
  const auto n = static_cast<std::int64_t>(positions.size());
  std::vector<Vec> normals;
  normals.reserve(triangles.size());
  for (const auto& t : triangles) {
    for (std::int64_t i : t) {
      if (i < 0 || i >= n) {
        throw std::invalid_argument("mesh_properties: vertex index " + std::to_string(i) +
                                    " out of range; expected 0 to " + std::to_string(n - 1));
      }
    }
    normals.push_back(cross(sub(positions[static_cast<std::size_t>(t[1])],
                                positions[static_cast<std::size_t>(t[0])]),
                            sub(positions[static_cast<std::size_t>(t[2])],
                                positions[static_cast<std::size_t>(t[0])])));
  }
  // Each undirected edge and the faces using it, in the order found, with whether the face
  // runs it from the smaller to the larger index (as render/edge_adjacency.cpp finds them).
  struct Use {
    std::size_t face;
    bool forward;
  };
  std::map<std::pair<std::int64_t, std::int64_t>, std::vector<Use>> uses;
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    const auto& t = triangles[f];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;  // degenerate: no edge
    for (int k = 0; k < 3; ++k) {
      const std::int64_t a = t[static_cast<std::size_t>(k)];
      const std::int64_t b = t[static_cast<std::size_t>((k + 1) % 3)];
      uses[{std::min(a, b), std::max(a, b)}].push_back({f, a < b});
    }
  }
  MeshProperties p;
  p.faces = static_cast<std::int64_t>(triangles.size());
  p.vertices = n;
  std::int64_t non_manifold = 0, misoriented = 0;
  // Edge records: pairs of consecutive uses, a lone last use is a boundary edge.
  struct Record {
    std::size_t f0, f1;
    bool boundary, same_way;
    std::pair<std::int64_t, std::int64_t> edge;
  };
  std::vector<Record> records;
  for (const auto& entry : uses) {
    const std::vector<Use>& list = entry.second;
    for (std::size_t i = 0; i < list.size(); i += 2) {
      if (i > 0) ++non_manifold;
      Record r{list[i].face, list[i].face, i + 1 >= list.size(), false, entry.first};
      if (!r.boundary) {
        r.f1 = list[i + 1].face;
        r.same_way = list[i].forward == list[i + 1].forward;
        if (r.same_way) ++misoriented;
      }
      records.push_back(r);
    }
  }
  p.edges = static_cast<std::int64_t>(records.size());
  for (const Record& r : records) p.boundary_edges += r.boundary ? 1 : 0;
  p.closed = p.boundary_edges == 0 && non_manifold == 0 && misoriented == 0 && p.edges > 0;

  // The bounding radius the renderer fits an object to: half the box's diagonal.
  Vec lo = positions.empty() ? Vec{0, 0, 0} : positions[0], hi = lo;
  for (const Vec& v : positions) {
    for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], v[i]), hi[i] = std::max(hi[i], v[i]);
  }
  const double bounding_radius = 0.5 * std::sqrt(dot(sub(hi, lo), sub(hi, lo)));
  const double per_radius =
      bounding_radius > 0 && std::isfinite(bounding_radius) ? 1 / bounding_radius : 0;
  auto edge_length = [&](const std::pair<std::int64_t, std::int64_t>& e) {
    const Vec d = sub(positions[static_cast<std::size_t>(e.first)],
                      positions[static_cast<std::size_t>(e.second)]);
    return std::sqrt(dot(d, d)) * per_radius;
  };
  double silhouette = 0, side_triangles = 0, side_length = 0;
  for (const Record& r : records) {
    const double length = edge_length(r.edge);
    if (r.boundary) {
      // Closed mode never has one; two-sided: multiplicity 1 whatever the light.
      silhouette += 1;
      side_triangles += 2;
      side_length += length;
      continue;
    }
    const double differ = disagree(normals[r.f0], normals[r.f1]);
    // Consistent winding: a silhouette edge when the faces disagree; the same way round
    // (two-sided only): when they agree.
    const double probability = r.same_way ? 1.0 - differ : differ;
    silhouette += probability;
    side_triangles += (p.closed ? 2.0 : 4.0) * probability;
    side_length += (p.closed ? 1.0 : 2.0) * probability * length;
  }
  p.silhouette_edges = silhouette;
  p.side_length = side_length;
  if (p.closed) {
    std::int64_t lit_able = 0;  // faces with an area: lit half the time
    for (const Vec& nrm : normals) lit_able += dot(nrm, nrm) > 0 ? 1 : 0;
    p.volume_triangles = side_triangles + static_cast<double>(lit_able);
    p.raster_triangles = 0.5 * static_cast<double>(p.faces);
  } else {
    p.volume_triangles = side_triangles + 2.0 * static_cast<double>(p.faces);
    p.raster_triangles = static_cast<double>(p.faces);
  }
  p.projected_share = projected_share(positions, triangles, camera_elevation_sine());
  p.shaded_vertices = static_cast<double>(shaded_vertex_count(triangles));
  return p;
}

namespace {

MeshProperties read_obj_mesh_properties(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SpecError(path, "", "cannot open the OBJ file for reading");
  std::vector<Vec> positions;
  std::vector<std::array<std::int64_t, 3>> triangles;
  std::string line;
  int line_number = 0;
  auto fail = [&](const std::string& what) {
    throw SpecError(path, "", "line " + std::to_string(line_number) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++line_number;
    if (line.size() < 2 || (line[1] != ' ' && line[1] != '\t')) continue;
    std::istringstream words(line.substr(2));
    if (line[0] == 'v') {
      Vec v{};
      if (!(words >> v[0] >> v[1] >> v[2])) fail("expected `v x y z`");
      for (double c : v) {
        // The renderer reads floats (render/mesh.h load_obj refuses the same lines).
        if (!(std::fabs(c) <= std::numeric_limits<float>::max())) {
          fail("expected `v x y z` with three finite numbers within a float's range, got \"" +
               line + "\"");
        }
      }
      positions.push_back(v);
    } else if (line[0] == 'f') {
      std::vector<std::int64_t> face;
      std::string word;
      while (words >> word) {
        if (word[0] == '#') break;
        std::int64_t index = 0;
        try {
          std::size_t used = 0;
          index = std::stoll(word.substr(0, word.find('/')), &used);
          if (used != word.substr(0, word.find('/')).size()) throw std::invalid_argument(word);
        } catch (const std::exception&) {
          fail("expected a vertex index, got \"" + word + "\"");
        }
        const auto count = static_cast<std::int64_t>(positions.size());
        const std::int64_t resolved = index < 0 ? count + index : index - 1;
        if (index == 0 || resolved < 0 || resolved >= count) {
          fail("vertex index " + std::to_string(index) + " out of range (" +
               std::to_string(count) + " vertices so far)");
        }
        face.push_back(resolved);
      }
      if (face.size() < 3) {
        fail("expected a face with at least 3 vertices, got " + std::to_string(face.size()));
      }
      for (std::size_t k = 1; k + 1 < face.size(); ++k) {
        triangles.push_back({face[0], face[k], face[k + 1]});
      }
    }
  }
  if (triangles.empty()) throw SpecError(path, "", "expected at least one face");
  return mesh_properties(positions, triangles);
}

}  // namespace

MeshProperties obj_mesh_properties(const std::string& path) {
  // Memoised by path, size and modification time: a plan asks for a scene's features over
  // and over (a 200 000-triangle file takes most of a second to read and measure).
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  const auto written = ec ? std::filesystem::file_time_type{}
                          : std::filesystem::last_write_time(path, ec);
  if (ec) return read_obj_mesh_properties(path);  // it says what is wrong with the file
  using Key = std::tuple<std::string, std::uintmax_t, std::filesystem::file_time_type>;
  static std::mutex mutex;
  static std::map<Key, MeshProperties> memo;
  const Key key{path, size, written};
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = memo.find(key); it != memo.end()) return it->second;
  }
  MeshProperties p = read_obj_mesh_properties(path);
  const std::lock_guard<std::mutex> lock(mutex);
  if (memo.size() >= 64) memo.clear();
  memo.emplace(key, p);
  return p;
}

MeshProperties mesh_properties_of(const std::string& name_or_path) {
  if (const MeshProperties* b = find_builtin_mesh_properties(name_or_path)) return *b;
  return obj_mesh_properties(name_or_path);
}

MeshProperties estimated_mesh_properties(std::int64_t faces) {
  double ratio = 0, side_length = 0;
  int closed = 0;
  for (const BuiltinMeshProperties& b : builtin_mesh_properties()) {
    if (!b.properties.closed) continue;
    ratio += b.properties.silhouette_edges / std::sqrt(static_cast<double>(b.properties.faces));
    side_length += b.properties.side_length;
    ++closed;
  }
  ratio /= closed;
  side_length /= closed;
  MeshProperties p;
  if (faces <= 0) return p;
  p.faces = faces;
  const auto f = static_cast<double>(p.faces);
  p.vertices = p.faces / 2 + 2;
  p.edges = 3 * p.faces / 2;
  p.closed = true;
  p.silhouette_edges = ratio * std::sqrt(f);
  // A silhouette's length in bounding radii does not grow with the faces (a sphere's is its
  // perimeter, however finely it is cut): the closed built-ins' mean.
  p.side_length = side_length;
  p.volume_triangles = f + 2 * p.silhouette_edges;
  p.raster_triangles = 0.5 * f;
  for (const BuiltinMeshProperties& b : builtin_mesh_properties()) {
    const double n = static_cast<double>(builtin_mesh_properties().size());
    p.projected_share += b.properties.projected_share / n;
    // Shaded per vertex as the built-ins are, on average.
    p.shaded_vertices += b.properties.shaded_vertices /
                         static_cast<double>(b.properties.vertices) *
                         static_cast<double>(p.vertices) / n;
  }
  return p;
}

}  // namespace frameplan::scene
