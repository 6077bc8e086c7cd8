#include "frameplan/render/shadows/silhouette.h"

#include <emmintrin.h>

#include <glm/geometric.hpp>

namespace frameplan::render {

FacePlanes make_face_planes(const std::vector<glm::vec3>& positions,
                            const std::vector<std::array<std::uint32_t, 3>>& triangles) {
  FacePlanes p;
  p.faces = static_cast<std::int64_t>(triangles.size());
  const std::size_t padded = (triangles.size() + 3) / 4 * 4;
  // Padding planes: n = 0, d = -1, so n . L + d = -1 is never > 0 (never lit).
  p.nx.assign(padded, 0.0f);
  p.ny.assign(padded, 0.0f);
  p.nz.assign(padded, 0.0f);
  p.d.assign(padded, -1.0f);
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    const glm::vec3 a = positions[triangles[f][0]];
    const glm::vec3 n = glm::cross(positions[triangles[f][1]] - a, positions[triangles[f][2]] - a);
    p.nx[f] = n.x;
    p.ny[f] = n.y;
    p.nz[f] = n.z;
    p.d[f] = -(n.x * a.x + n.y * a.y + n.z * a.z);
    if (n.x == 0.0f && n.y == 0.0f && n.z == 0.0f) p.d[f] = -1.0f;  // zero area: never lit
  }
  return p;
}

SilhouetteEdges make_silhouette_edges(const Mesh& mesh, const EdgeAdjacency& adjacency) {
  SilhouetteEdges e;
  e.f0.reserve(adjacency.edges.size());
  e.f1.reserve(adjacency.edges.size());
  e.sign1.reserve(adjacency.edges.size());
  for (const Edge& edge : adjacency.edges) {
    e.f0.push_back(edge.face0);
    if (edge.face1 == EdgeAdjacency::kNoFace) {
      e.f1.push_back(edge.face0);
      e.sign1.push_back(0);
    } else {
      e.f1.push_back(edge.face1);
      // +1 when face1 runs v1 -> v0 (consistent winding), -1 when it runs v0 -> v1 too.
      const auto& t = mesh.triangles[edge.face1];
      bool same_way = false;
      for (int k = 0; k < 3; ++k) {
        if (t[k] == edge.v0 && t[(k + 1) % 3] == edge.v1) same_way = true;
      }
      e.sign1.push_back(same_way ? -1 : 1);
    }
  }
  return e;
}

namespace {

// Per-face contribution (multiple of v0 -> v1 in the face's own winding): lit +1, unlit
// 0 (closed) or -1 (two-sided). Face1 runs the other way (sign1 = +1) or is absent (0).
inline int contribution(std::uint8_t lit, bool two_sided) {
  return lit ? 1 : (two_sided ? -1 : 0);
}

void classify_scalar(const FacePlanes& p, glm::vec3 l, std::uint8_t* lit) {
  const std::size_t n = p.nx.size();
  for (std::size_t f = 0; f < n; ++f) {
    // The same operations, in the same order, as the SSE2 kernel: ((nx*lx + ny*ly) + nz*lz) + d.
    const float s = ((p.nx[f] * l.x + p.ny[f] * l.y) + p.nz[f] * l.z) + p.d[f];
    lit[f] = s > 0.0f ? 1 : 0;
  }
}

void classify_sse2(const FacePlanes& p, glm::vec3 l, std::uint8_t* lit) {
  const std::size_t n = p.nx.size();  // a multiple of 4
  const __m128 lx = _mm_set1_ps(l.x), ly = _mm_set1_ps(l.y), lz = _mm_set1_ps(l.z);
  const __m128 zero = _mm_setzero_ps();
  for (std::size_t f = 0; f < n; f += 4) {
    __m128 s = _mm_add_ps(_mm_mul_ps(_mm_loadu_ps(&p.nx[f]), lx),
                          _mm_mul_ps(_mm_loadu_ps(&p.ny[f]), ly));
    s = _mm_add_ps(s, _mm_mul_ps(_mm_loadu_ps(&p.nz[f]), lz));
    s = _mm_add_ps(s, _mm_loadu_ps(&p.d[f]));
    const int mask = _mm_movemask_ps(_mm_cmpgt_ps(s, zero));
    lit[f] = static_cast<std::uint8_t>(mask & 1);
    lit[f + 1] = static_cast<std::uint8_t>((mask >> 1) & 1);
    lit[f + 2] = static_cast<std::uint8_t>((mask >> 2) & 1);
    lit[f + 3] = static_cast<std::uint8_t>((mask >> 3) & 1);
  }
}

void edges_scalar(const SilhouetteEdges& e, const std::uint8_t* lit, bool two_sided,
                  std::vector<SilhouetteEdge>& out) {
  const std::size_t n = e.f0.size();
  for (std::size_t i = 0; i < n; ++i) {
    const int m = contribution(lit[e.f0[i]], two_sided) -
                  e.sign1[i] * contribution(lit[e.f1[i]], two_sided);
    if (m != 0) out.push_back({static_cast<std::uint32_t>(i), m});
  }
}

// Four edges at a time: gather the facing bytes, compute the multiplicities in 16-bit
// lanes and skip groups with no silhouette edge (most of them) with one movemask.
void edges_sse2(const SilhouetteEdges& e, const std::uint8_t* lit, bool two_sided,
                std::vector<SilhouetteEdge>& out) {
  const std::size_t n = e.f0.size();
  const __m128i unlit_value = _mm_set1_epi16(two_sided ? -1 : 0);
  const __m128i one = _mm_set1_epi16(1);
  const __m128i zero = _mm_setzero_si128();
  std::size_t i = 0;
  alignas(16) std::int16_t m[8];
  for (; i + 8 <= n; i += 8) {
    const __m128i l0 = _mm_set_epi16(lit[e.f0[i + 7]], lit[e.f0[i + 6]], lit[e.f0[i + 5]],
                                     lit[e.f0[i + 4]], lit[e.f0[i + 3]], lit[e.f0[i + 2]],
                                     lit[e.f0[i + 1]], lit[e.f0[i]]);
    const __m128i l1 = _mm_set_epi16(lit[e.f1[i + 7]], lit[e.f1[i + 6]], lit[e.f1[i + 5]],
                                     lit[e.f1[i + 4]], lit[e.f1[i + 3]], lit[e.f1[i + 2]],
                                     lit[e.f1[i + 1]], lit[e.f1[i]]);
    const __m128i s1 = _mm_set_epi16(e.sign1[i + 7], e.sign1[i + 6], e.sign1[i + 5],
                                     e.sign1[i + 4], e.sign1[i + 3], e.sign1[i + 2],
                                     e.sign1[i + 1], e.sign1[i]);
    // contribution = lit ? 1 : unlit_value, as a select with the lit mask.
    const __m128i k0 = _mm_cmpeq_epi16(l0, one);
    const __m128i k1 = _mm_cmpeq_epi16(l1, one);
    const __m128i c0 = _mm_or_si128(_mm_and_si128(k0, one), _mm_andnot_si128(k0, unlit_value));
    const __m128i c1 = _mm_or_si128(_mm_and_si128(k1, one), _mm_andnot_si128(k1, unlit_value));
    const __m128i mult = _mm_sub_epi16(c0, _mm_mullo_epi16(s1, c1));
    const int nonzero = ~_mm_movemask_epi8(_mm_cmpeq_epi16(mult, zero)) & 0xffff;
    if (nonzero == 0) continue;
    _mm_store_si128(reinterpret_cast<__m128i*>(m), mult);
    for (int k = 0; k < 8; ++k) {
      if (m[k] != 0) out.push_back({static_cast<std::uint32_t>(i + static_cast<std::size_t>(k)), m[k]});
    }
  }
  for (; i < n; ++i) {
    const int mm = contribution(lit[e.f0[i]], two_sided) -
                   e.sign1[i] * contribution(lit[e.f1[i]], two_sided);
    if (mm != 0) out.push_back({static_cast<std::uint32_t>(i), mm});
  }
}

}  // namespace

std::size_t extract_silhouette(SilhouetteKernel kernel, const FacePlanes& planes,
                               const SilhouetteEdges& edges, glm::vec3 light, bool two_sided,
                               std::vector<std::uint8_t>& lit, std::vector<SilhouetteEdge>& out) {
  lit.resize(planes.nx.size());
  out.clear();
  if (kernel == SilhouetteKernel::kSse2) {
    classify_sse2(planes, light, lit.data());
    edges_sse2(edges, lit.data(), two_sided, out);
  } else {
    classify_scalar(planes, light, lit.data());
    edges_scalar(edges, lit.data(), two_sided, out);
  }
  return out.size();
}

}  // namespace frameplan::render
