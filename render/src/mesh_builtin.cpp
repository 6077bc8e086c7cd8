// The procedural stand-ins for the thesis's meshes (docs/design.md decision 4). Each is built
// from primitives whose triangle counts are exact by construction:
//   closed lathe (two poles, `rings` - 1 rings of `segments` vertices): 2 x segments x (rings - 1)
//   torus (u x v grid, wrapped both ways):                            2 x u x v
//   open grid (u x v quads):                                          2 x u x v
//   car        = lathe 22 x 38                         = 1628
//   shapes     = torus 24 x 32 + lathe 26 x 51         = 1536 + 2600 = 4136
//   battleship = lathe 32 x 152                        = 9664
//   tiger      = open arched grid 23 x 13 + a tail flap = 598 + 1 = 599
#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include <glm/geometric.hpp>

#include "frameplan/render/mesh.h"

namespace frameplan::render {
namespace {

constexpr float kPi = 3.14159265358979323846f;

using Surface = std::function<glm::vec3(float u, float v)>;

// Makes the triangles from `first_triangle` on wind counter-clockwise seen from outside
// (positive enclosed volume relative to the component's own centre).
void orient_outward(Mesh& m, std::size_t first_vertex, std::size_t first_triangle) {
  glm::vec3 centre(0.0f);
  for (std::size_t i = first_vertex; i < m.positions.size(); ++i) centre += m.positions[i];
  centre /= static_cast<float>(m.positions.size() - first_vertex);
  double volume = 0;
  for (std::size_t i = first_triangle; i < m.triangles.size(); ++i) {
    const auto& t = m.triangles[i];
    volume += glm::dot(m.positions[t[0]] - centre,
                       glm::cross(m.positions[t[1]] - centre, m.positions[t[2]] - centre));
  }
  if (volume < 0) {
    for (std::size_t i = first_triangle; i < m.triangles.size(); ++i) {
      std::swap(m.triangles[i][1], m.triangles[i][2]);
    }
  }
}

// A closed surface of revolution-like topology: f(u, v), u in [0, 1) around, v in [0, 1]
// from pole to pole (f(*, 0) and f(*, 1) are the poles).
void append_lathe(Mesh& m, int segments, int rings, const Surface& f) {
  const auto base = static_cast<std::uint32_t>(m.positions.size());
  const std::size_t first_triangle = m.triangles.size();
  m.positions.push_back(f(0.0f, 0.0f));
  for (int r = 1; r < rings; ++r) {
    const float v = static_cast<float>(r) / static_cast<float>(rings);
    for (int s = 0; s < segments; ++s) {
      m.positions.push_back(f(static_cast<float>(s) / static_cast<float>(segments), v));
    }
  }
  m.positions.push_back(f(0.0f, 1.0f));
  const std::uint32_t south = static_cast<std::uint32_t>(m.positions.size()) - 1;
  auto ring_vertex = [&](int r, int s) {
    return base + 1 + static_cast<std::uint32_t>((r - 1) * segments + (s % segments));
  };
  for (int s = 0; s < segments; ++s) {
    m.triangles.push_back({base, ring_vertex(1, s + 1), ring_vertex(1, s)});
  }
  for (int r = 1; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const std::uint32_t a = ring_vertex(r, s), b = ring_vertex(r, s + 1);
      const std::uint32_t c = ring_vertex(r + 1, s), d = ring_vertex(r + 1, s + 1);
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
    }
  }
  for (int s = 0; s < segments; ++s) {
    m.triangles.push_back({south, ring_vertex(rings - 1, s), ring_vertex(rings - 1, s + 1)});
  }
  orient_outward(m, base, first_triangle);
}

void append_torus(Mesh& m, int around, int tube, float major, float minor, glm::vec3 centre) {
  const auto base = static_cast<std::uint32_t>(m.positions.size());
  const std::size_t first_triangle = m.triangles.size();
  for (int i = 0; i < around; ++i) {
    const float a = 2 * kPi * static_cast<float>(i) / static_cast<float>(around);
    for (int j = 0; j < tube; ++j) {
      const float b = 2 * kPi * static_cast<float>(j) / static_cast<float>(tube);
      const float r = major + minor * std::cos(b);
      m.positions.push_back(centre + glm::vec3(r * std::cos(a), minor * std::sin(b), r * std::sin(a)));
    }
  }
  auto vertex = [&](int i, int j) {
    return base + static_cast<std::uint32_t>((i % around) * tube + (j % tube));
  };
  for (int i = 0; i < around; ++i) {
    for (int j = 0; j < tube; ++j) {
      m.triangles.push_back({vertex(i, j), vertex(i, j + 1), vertex(i + 1, j + 1)});
      m.triangles.push_back({vertex(i, j), vertex(i + 1, j + 1), vertex(i + 1, j)});
    }
  }
  // A torus's volume about its own centre is positive when outward; same rule.
  orient_outward(m, base, first_triangle);
}

float signed_pow(float x, float e) { return std::copysign(std::pow(std::fabs(x), e), x); }

float bump(float x, float centre, float half_width) {
  const float t = (x - centre) / half_width;
  return t * t >= 1.0f ? 0.0f : (1 - t * t) * (1 - t * t);
}

Mesh make_car() {
  Mesh m;
  m.name = "car";
  // Along x from the front bumper (v = 0) to the back (v = 1); boxy cross-sections
  // (superellipse exponent 4) with a cabin on top.
  append_lathe(m, 22, 38, [](float u, float v) {
    const float along = -std::cos(kPi * v);               // -1 .. 1
    const float taper = std::pow(std::max(std::sin(kPi * v), 0.0f), 0.25f);  // blunt ends
    const float x = 2.2f * along;
    const float a = 2 * kPi * u;
    const float c = signed_pow(std::cos(a), 0.5f);
    const float s = signed_pow(std::sin(a), 0.5f);
    const float cabin = 0.45f * bump(x, 0.15f, 1.1f);
    const float height = s > 0 ? 0.45f + cabin : 0.3f;
    const float width = 0.9f - 0.25f * (s > 0 ? bump(x, 0.15f, 1.1f) * s : 0.0f);
    return glm::vec3(x, 0.3f + taper * height * s, taper * width * c);
  });
  return m;
}

Mesh make_shapes() {
  Mesh m;
  m.name = "shapes";
  append_torus(m, 24, 32, 1.0f, 0.38f, glm::vec3(-1.55f, 0.0f, 0.0f));
  // A rounded box (superellipsoid) beside the torus.
  append_lathe(m, 26, 51, [](float u, float v) {
    const float polar = kPi * v;
    const float a = 2 * kPi * u;
    const float e = 0.5f;
    const float ring = signed_pow(std::sin(polar), e);
    return glm::vec3(1.5f + 1.0f * ring * signed_pow(std::cos(a), e),
                     1.0f * signed_pow(std::cos(polar), e),
                     1.0f * ring * signed_pow(std::sin(a), e));
  });
  return m;
}

Mesh make_battleship() {
  Mesh m;
  m.name = "battleship";
  // A long hull along x (bow at v = 0), a flat deck, three turreted superstructures.
  append_lathe(m, 32, 152, [](float u, float v) {
    const float along = -std::cos(kPi * v);
    const float x = 5.0f * along;
    const float bow = std::pow(std::max(std::sin(kPi * v), 0.0f), 0.6f);  // sharper ends
    const float a = 2 * kPi * u;
    const float c = signed_pow(std::cos(a), 0.6f);
    const float s = signed_pow(std::sin(a), 0.6f);
    const float towers = 0.9f * bump(x, -1.6f, 0.7f) + 1.3f * bump(x, 0.4f, 0.8f) +
                         0.6f * bump(x, 2.4f, 0.6f);
    const float upper = 0.3f + towers * std::pow(std::max(s, 0.0f), 4.0f);
    const float height = s > 0 ? upper : 0.45f;
    const float beam = 0.75f * (1.0f - 0.35f * towers * std::max(s, 0.0f) / 1.3f);
    return glm::vec3(x, bow * height * s, bow * beam * c);
  });
  return m;
}

Mesh make_tiger() {
  Mesh m;
  m.name = "tiger";
  // An open arched shell (a crouching back, open underneath) on a 23 x 13 grid: 598
  // triangles; a tail flap on the back edge makes 599.
  const int across = 23;
  const int along = 13;
  for (int j = 0; j <= along; ++j) {
    const float t = static_cast<float>(j) / along;  // 0 head .. 1 rump
    const float x = -1.8f + 3.6f * t;
    const float girth = 0.55f + 0.25f * std::sin(kPi * t) + 0.2f * bump(t, 0.1f, 0.2f);
    const float hump = 0.15f * std::sin(2 * kPi * t);
    for (int i = 0; i <= across; ++i) {
      const float a = kPi * static_cast<float>(i) / across;  // 0 .. pi over the back
      m.positions.push_back(glm::vec3(x, 0.2f + hump + girth * std::sin(a), girth * 1.1f * std::cos(a)));
    }
  }
  auto vertex = [&](int i, int j) { return static_cast<std::uint32_t>(j * (across + 1) + i); };
  for (int j = 0; j < along; ++j) {
    for (int i = 0; i < across; ++i) {
      m.triangles.push_back({vertex(i, j), vertex(i + 1, j + 1), vertex(i + 1, j)});
      m.triangles.push_back({vertex(i, j), vertex(i, j + 1), vertex(i + 1, j + 1)});
    }
  }
  // Outward = away from the shell's axis (the x axis at y = 0.2).
  double outward = 0;
  for (const auto& t : m.triangles) {
    const glm::vec3 n = glm::cross(m.positions[t[1]] - m.positions[t[0]],
                                   m.positions[t[2]] - m.positions[t[0]]);
    glm::vec3 radial = m.positions[t[0]] - glm::vec3(m.positions[t[0]].x, 0.2f, 0.0f);
    outward += glm::dot(n, radial);
  }
  if (outward < 0) {
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
  }
  // The tail: one triangle on the rump's boundary edge at the top of the back, wound
  // against the face that already uses that edge so the orientation stays consistent.
  const std::uint32_t a = vertex(across / 2, along), b = vertex(across / 2 + 1, along);
  m.positions.push_back(glm::vec3(2.6f, 0.9f, 0.0f));
  const auto tail = static_cast<std::uint32_t>(m.positions.size()) - 1;
  bool forward = false;  // whether a neighbour runs a -> b
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) {
      if (t[k] == a && t[(k + 1) % 3] == b) forward = true;
    }
  }
  m.triangles.push_back(forward ? std::array<std::uint32_t, 3>{b, a, tail}
                                : std::array<std::uint32_t, 3>{a, b, tail});
  return m;
}

}  // namespace

Mesh make_builtin_mesh(const std::string& name) {
  Mesh m;
  if (name == "tiger") {
    m = make_tiger();
  } else if (name == "car") {
    m = make_car();
  } else if (name == "shapes") {
    m = make_shapes();
  } else if (name == "battleship") {
    m = make_battleship();
  } else {
    throw std::invalid_argument("unknown built-in mesh '" + name +
                                "'; expected tiger, car, shapes or battleship");
  }
  compute_normals(m);
  return m;
}

Mesh load_mesh(const std::string& name_or_path) {
  if (name_or_path == "tiger" || name_or_path == "car" || name_or_path == "shapes" ||
      name_or_path == "battleship") {
    return make_builtin_mesh(name_or_path);
  }
  return load_obj(name_or_path);
}

void compute_normals(Mesh& mesh) {
  mesh.normals.assign(mesh.positions.size(), glm::vec3(0.0f));
  for (const auto& t : mesh.triangles) {
    const glm::vec3 n = glm::cross(mesh.positions[t[1]] - mesh.positions[t[0]],
                                   mesh.positions[t[2]] - mesh.positions[t[0]]);
    if (!(glm::dot(n, n) > 0.0f) || !std::isfinite(n.x + n.y + n.z)) continue;
    for (int k = 0; k < 3; ++k) mesh.normals[t[k]] += n;
  }
  for (glm::vec3& n : mesh.normals) {
    const float len = glm::length(n);
    n = len > 0.0f && std::isfinite(len) ? n / len : glm::vec3(0.0f, 1.0f, 0.0f);
  }
}

Bounds bounds(const Mesh& mesh) {
  Bounds b;
  if (mesh.positions.empty()) return b;
  b.min = b.max = mesh.positions[0];
  for (const glm::vec3& p : mesh.positions) {
    b.min = glm::min(b.min, p);
    b.max = glm::max(b.max, p);
  }
  return b;
}

}  // namespace frameplan::render
