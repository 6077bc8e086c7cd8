// Wavefront OBJ reading (mesh.h): positions and faces; polygons become triangle fans.
#include <charconv>
#include <cmath>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "frameplan/render/mesh.h"

namespace frameplan::render {

ObjError::ObjError(std::string file, int line, const std::string& expected)
    : std::invalid_argument(file + ":" + std::to_string(line) + ": " + expected),
      file_(std::move(file)),
      line_(line) {}

namespace {

std::string_view next_token(std::string_view& rest) {
  std::size_t start = rest.find_first_not_of(" \t\r");
  if (start == std::string_view::npos) {
    rest = {};
    return {};
  }
  std::size_t end = rest.find_first_of(" \t\r", start);
  if (end == std::string_view::npos) end = rest.size();
  std::string_view token = rest.substr(start, end - start);
  rest.remove_prefix(end);
  return token;
}

bool parse_float(std::string_view s, float& out) {
  // std::from_chars for float is in GCC 12's libstdc++.
  const auto result = std::from_chars(s.data(), s.data() + s.size(), out);
  return result.ec == std::errc() && result.ptr == s.data() + s.size() && std::isfinite(out);
}

struct PendingIndex {
  long long index;  // 1-based, or negative (relative) resolved at parse time
  int line;
};

}  // namespace

Mesh load_obj(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ObjError(path, 0, "cannot open the OBJ file for reading");
  Mesh mesh;
  mesh.name = path;
  std::vector<PendingIndex> corners;  // three per triangle
  std::vector<PendingIndex> polygon;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    std::string_view rest(text);
    if (const std::size_t hash = rest.find('#'); hash != std::string_view::npos) {
      rest = rest.substr(0, hash);
    }
    const std::string_view keyword = next_token(rest);
    if (keyword.empty()) continue;
    if (keyword == "v") {
      float xyz[3];
      for (float& c : xyz) {
        const std::string_view token = next_token(rest);
        if (!parse_float(token, c)) {
          throw ObjError(path, line,
                         "expected `v x y z` with three finite numbers, got '" + text + "'");
        }
      }
      const std::string_view w = next_token(rest);
      float ignored = 0;
      if (!w.empty() && !parse_float(w, ignored)) {
        throw ObjError(path, line, "expected an optional finite w after `v x y z`, got '" +
                                       std::string(w) + "'");
      }
      if (!next_token(rest).empty()) {
        throw ObjError(path, line, "expected at most four numbers after `v`");
      }
      mesh.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
    } else if (keyword == "f") {
      polygon.clear();
      for (std::string_view token = next_token(rest); !token.empty(); token = next_token(rest)) {
        const std::string_view position = token.substr(0, token.find('/'));
        long long index = 0;
        const auto result =
            std::from_chars(position.data(), position.data() + position.size(), index);
        if (result.ec != std::errc() || result.ptr != position.data() + position.size() ||
            index == 0) {
          throw ObjError(path, line,
                         "expected face vertices `v`, `v/vt`, `v//vn` or `v/vt/vn` with a "
                         "non-zero vertex index, got '" + std::string(token) + "'");
        }
        if (index < 0) {
          index += static_cast<long long>(mesh.positions.size()) + 1;
          if (index < 1) {
            throw ObjError(path, line, "relative vertex index '" + std::string(position) +
                                           "' points before the first vertex");
          }
        }
        polygon.push_back({index, line});
      }
      if (polygon.size() < 3) {
        throw ObjError(path, line, "expected a face with at least three vertices, got " +
                                       std::to_string(polygon.size()));
      }
      for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
        corners.push_back(polygon[0]);
        corners.push_back(polygon[k]);
        corners.push_back(polygon[k + 1]);
      }
    } else if (keyword == "vt" || keyword == "vn" || keyword == "vp" || keyword == "o" ||
               keyword == "g" || keyword == "s" || keyword == "usemtl" || keyword == "mtllib" ||
               keyword == "l" || keyword == "p") {
      continue;
    } else {
      throw ObjError(path, line,
                     "expected an OBJ statement (v, f, vt, vn, vp, o, g, s, usemtl, mtllib, l, "
                     "p), got '" + std::string(keyword) + "'");
    }
  }
  if (corners.empty()) throw ObjError(path, 0, "expected at least one face (`f` line)");
  mesh.triangles.reserve(corners.size() / 3);
  for (std::size_t i = 0; i < corners.size(); i += 3) {
    std::array<std::uint32_t, 3> t{};
    for (int k = 0; k < 3; ++k) {
      const PendingIndex& c = corners[i + k];
      if (c.index > static_cast<long long>(mesh.positions.size())) {
        throw ObjError(path, c.line, "vertex index " + std::to_string(c.index) +
                                         " is past the last vertex (" +
                                         std::to_string(mesh.positions.size()) + " in the file)");
      }
      t[k] = static_cast<std::uint32_t>(c.index - 1);
    }
    mesh.triangles.push_back(t);
  }
  compute_normals(mesh);
  return mesh;
}

}  // namespace frameplan::render
