#include "frameplan/sim/physics/collision.h"

#include <algorithm>
#include <cmath>

namespace frameplan::sim::physics {
namespace {

void add_point(Manifold* m, const Vec3& p, double sep, std::uint16_t feature) {
  if (m->count >= Manifold::kMaxPoints) return;
  m->points[m->count++] = {p, sep, feature};
}

bool sphere_sphere(const ShapeInstance& a, const ShapeInstance& b, double margin, Manifold* out) {
  const Vec3 d = b.position_m - a.position_m;
  const double dist2 = dot(d, d);
  const double rsum = a.radius_m + b.radius_m;
  if (dist2 > (rsum + margin) * (rsum + margin)) return false;
  const double dist = std::sqrt(dist2);
  out->normal = dist > 1e-12 ? d * (1.0 / dist) : Vec3{0, 1, 0};
  const double sep = dist - rsum;
  add_point(out, a.position_m + out->normal * (a.radius_m + 0.5 * sep), sep, 0);
  return true;
}

// Sphere s against box b; normal from the box towards the sphere.
bool sphere_box(const ShapeInstance& s, const ShapeInstance& b, double margin, Vec3* normal,
                Vec3* point, double* sep) {
  const Vec3 local = b.rotation.transpose_times(s.position_m - b.position_m);
  const Vec3& he = b.half_extents_m;
  const Vec3 q{std::clamp(local.x, -he.x, he.x), std::clamp(local.y, -he.y, he.y),
               std::clamp(local.z, -he.z, he.z)};
  const Vec3 d = local - q;
  const double d2 = dot(d, d);
  Vec3 n_local;
  double separation;
  Vec3 box_point = q;
  if (d2 > 1e-18) {
    const double dist = std::sqrt(d2);
    separation = dist - s.radius_m;
    if (separation > margin) return false;
    n_local = d * (1.0 / dist);
  } else {  // centre inside the box: leave through the nearest face
    int axis = 0;
    double best = he.x - std::fabs(local.x);
    for (int k = 1; k < 3; ++k) {
      const double pen = he[k] - std::fabs(local[k]);
      if (pen < best) { best = pen; axis = k; }
    }
    n_local = Vec3{};
    n_local[axis] = local[axis] >= 0 ? 1.0 : -1.0;
    box_point[axis] = n_local[axis] * he[axis];
    separation = -best - s.radius_m;
  }
  const Vec3 sphere_point = local - n_local * s.radius_m;
  *normal = b.rotation * n_local;
  *point = b.position_m + b.rotation * ((box_point + sphere_point) * 0.5);
  *sep = separation;
  return true;
}

struct Obb {
  Vec3 c;
  Vec3 axis[3];
  Vec3 he;
};

Obb make_obb(const ShapeInstance& s) {
  return {s.position_m, {s.rotation.column(0), s.rotation.column(1), s.rotation.column(2)},
          s.half_extents_m};
}

double projected_radius(const Obb& o, const Vec3& l) {
  return o.he.x * std::fabs(dot(o.axis[0], l)) + o.he.y * std::fabs(dot(o.axis[1], l)) +
         o.he.z * std::fabs(dot(o.axis[2], l));
}

// Clips `in` (count n) to the half-space dot(p, plane_n) <= offset.
int clip(const Vec3* in, int n, const Vec3& plane_n, double offset, Vec3* out) {
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3& p = in[i];
    const Vec3& q = in[(i + 1) % n];
    const double dp = dot(p, plane_n) - offset;
    const double dq = dot(q, plane_n) - offset;
    if (dp <= 0) out[m++] = p;
    if ((dp < 0 && dq > 0) || (dp > 0 && dq < 0)) {
      out[m++] = p + (q - p) * (dp / (dp - dq));
    }
  }
  return m;
}

// Keeps at most four points spanning the largest area: the deepest, the one farthest from it,
// the one making the largest triangle with those two, and the largest on the other side.
// Fewer, well-spread points make the solver converge faster and symmetrically.
constexpr int kKeepAll = 8;
void reduce_to_four(const ContactPoint* pts, int n, const Vec3& normal, Manifold* out) {
  if (n <= kKeepAll) {
    for (int k = 0; k < n; ++k) add_point(out, pts[k].point_m, pts[k].separation_m, pts[k].feature);
    return;
  }
  int a = 0;
  for (int k = 1; k < n; ++k) if (pts[k].separation_m < pts[a].separation_m) a = k;
  int b = a == 0 ? 1 : 0;
  double best = -1;
  for (int k = 0; k < n; ++k) {
    const Vec3 d = pts[k].point_m - pts[a].point_m;
    if (dot(d, d) > best) { best = dot(d, d); b = k; }
  }
  auto area = [&](int i, int j, int k) {
    return dot(cross(pts[j].point_m - pts[i].point_m, pts[k].point_m - pts[i].point_m), normal);
  };
  int c = -1, d = -1;
  double c_area = 0, d_area = 0;
  for (int k = 0; k < n; ++k) {
    if (k == a || k == b) continue;
    const double s = area(a, b, k);
    if (c < 0 || s > c_area) { c_area = s; c = k; }
    if (d < 0 || s < d_area) { d_area = s; d = k; }
  }
  for (int k : {a, b, c, d}) {
    if (k < 0) continue;
    if ((k == d && d == c)) continue;
    add_point(out, pts[k].point_m, pts[k].separation_m, pts[k].feature);
  }
}

// Face manifold: reference box r (face normal n, from r towards i), incident box i.
void face_contact(const Obb& r, int axis, const Vec3& n, const Obb& inc, double margin,
                  std::uint16_t feature_base, Manifold* out) {
  const Vec3 face_c = r.c + n * r.he[axis];
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  // Incident face: the one of `inc` most anti-parallel to n.
  int j = 0;
  double best = -1;
  for (int k = 0; k < 3; ++k) {
    const double d = std::fabs(dot(inc.axis[k], n));
    if (d > best) { best = d; j = k; }
  }
  const double sgn = dot(inc.axis[j], n) > 0 ? -1.0 : 1.0;
  const Vec3 ic = inc.c + inc.axis[j] * (sgn * inc.he[j]);
  const int k1 = (j + 1) % 3, k2 = (j + 2) % 3;
  const Vec3 e1 = inc.axis[k1] * inc.he[k1];
  const Vec3 e2 = inc.axis[k2] * inc.he[k2];
  Vec3 poly_a[16] = {ic + e1 + e2, ic - e1 + e2, ic - e1 - e2, ic + e1 - e2};
  Vec3 poly_b[16];
  int n_pts = 4;
  const Vec3 planes[4] = {r.axis[u], -r.axis[u], r.axis[v], -r.axis[v]};
  const double offsets[4] = {dot(r.axis[u], face_c) + r.he[u], -dot(r.axis[u], face_c) + r.he[u],
                             dot(r.axis[v], face_c) + r.he[v], -dot(r.axis[v], face_c) + r.he[v]};
  Vec3* src = poly_a;
  Vec3* dst = poly_b;
  for (int p = 0; p < 4 && n_pts > 0; ++p) {
    n_pts = clip(src, n_pts, planes[p], offsets[p], dst);
    std::swap(src, dst);
  }
  ContactPoint found[16];
  int n_found = 0;
  for (int k = 0; k < n_pts; ++k) {
    const double sep = dot(src[k] - face_c, n);
    if (sep > margin) continue;
    const Vec3 p = src[k] - n * (0.5 * sep);
    bool duplicate = false;  // clipping nearly equal faces yields near-coincident points
    for (int q = 0; q < n_found && !duplicate; ++q) {
      const Vec3 d = found[q].point_m - p;
      duplicate = dot(d, d) < 1e-8;
    }
    if (!duplicate) found[n_found++] = {p, sep, static_cast<std::uint16_t>(feature_base + k)};
  }
  reduce_to_four(found, n_found, n, out);
}

bool box_box(const ShapeInstance& sa, const ShapeInstance& sb, double margin, Manifold* out) {
  const Obb a = make_obb(sa), b = make_obb(sb);
  const Vec3 t = b.c - a.c;
  double face_a_sep = -1e300, face_b_sep = -1e300, edge_sep = -1e300;
  int face_a = 0, face_b = 0, edge_i = 0, edge_j = 0;
  Vec3 edge_axis{};
  for (int i = 0; i < 3; ++i) {
    const double s = std::fabs(dot(t, a.axis[i])) - a.he[i] - projected_radius(b, a.axis[i]);
    if (s > margin) return false;
    if (s > face_a_sep) { face_a_sep = s; face_a = i; }
  }
  for (int i = 0; i < 3; ++i) {
    const double s = std::fabs(dot(t, b.axis[i])) - b.he[i] - projected_radius(a, b.axis[i]);
    if (s > margin) return false;
    if (s > face_b_sep) { face_b_sep = s; face_b = i; }
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      Vec3 l = cross(a.axis[i], b.axis[j]);
      const double len = length(l);
      if (len < 1e-6) continue;  // parallel edges: covered by the face axes
      l *= 1.0 / len;
      const double s = std::fabs(dot(t, l)) - projected_radius(a, l) - projected_radius(b, l);
      if (s > margin) return false;
      if (s > edge_sep) { edge_sep = s; edge_i = i; edge_j = j; edge_axis = l; }
    }
  }
  constexpr double kRel = 0.95, kAbs = 0.01;  // hysteresis towards face axes (and towards A)
  const double face_sep = std::max(face_a_sep, face_b_sep);
  const double tol = kAbs * std::min(std::min(a.he.x, a.he.y), std::min(a.he.z, b.he.x));
  // Relative hysteresis only for penetration; a separated (speculative) pair compares plainly.
  auto clearly_more = [&](double s, double than) {
    return than < 0.0 ? (s > kRel * than + tol && s > than + 1e-9) : s > than + tol;
  };
  if (clearly_more(edge_sep, face_sep)) {
    Vec3 l = dot(edge_axis, t) < 0 ? -edge_axis : edge_axis;
    Vec3 pa = a.c, pb = b.c;
    for (int k = 0; k < 3; ++k) {
      if (k != edge_i) pa += a.axis[k] * ((dot(a.axis[k], l) >= 0 ? 1.0 : -1.0) * a.he[k]);
      if (k != edge_j) pb += b.axis[k] * ((dot(b.axis[k], l) >= 0 ? -1.0 : 1.0) * b.he[k]);
    }
    const Vec3& da = a.axis[edge_i];
    const Vec3& db = b.axis[edge_j];
    const Vec3 r = pa - pb;
    const double c = dot(da, db);
    const double denom = 1.0 - c * c;
    double sa_param = 0.0, sb_param = 0.0;
    if (denom > 1e-12) {
      sa_param = (c * dot(db, r) - dot(da, r)) / denom;
      sa_param = std::clamp(sa_param, -a.he[edge_i], a.he[edge_i]);
    }
    sb_param = std::clamp(dot(db, r) + c * sa_param, -b.he[edge_j], b.he[edge_j]);
    const Vec3 qa = pa + da * sa_param;
    const Vec3 qb = pb + db * sb_param;
    out->normal = l;
    add_point(out, (qa + qb) * 0.5, edge_sep, static_cast<std::uint16_t>(0x200 + 3 * edge_i + edge_j));
    return true;
  }
  if (clearly_more(face_b_sep, face_a_sep)) {
    // Reference face on B; its normal points from B towards A.
    const Vec3 n = dot(t, b.axis[face_b]) > 0 ? -b.axis[face_b] : b.axis[face_b];
    face_contact(b, face_b, n, a, margin, static_cast<std::uint16_t>(0x100 + 0x10 * face_b), out);
    out->normal = -n;
  } else {
    const Vec3 n = dot(t, a.axis[face_a]) >= 0 ? a.axis[face_a] : -a.axis[face_a];
    face_contact(a, face_a, n, b, margin, static_cast<std::uint16_t>(0x10 * face_a), out);
    out->normal = n;
  }
  return out->count > 0;
}

}  // namespace

bool collide(const ShapeInstance& a, const ShapeInstance& b, double margin_m, Manifold* out) {
  out->count = 0;
  if (a.shape == Shape::kSphere && b.shape == Shape::kSphere) return sphere_sphere(a, b, margin_m, out);
  if (a.shape == Shape::kBox && b.shape == Shape::kBox) return box_box(a, b, margin_m, out);
  Vec3 n, p;
  double sep;
  if (a.shape == Shape::kSphere) {  // normal from box b towards sphere a: flip
    if (!sphere_box(a, b, margin_m, &n, &p, &sep)) return false;
    out->normal = -n;
  } else {
    if (!sphere_box(b, a, margin_m, &n, &p, &sep)) return false;
    out->normal = n;
  }
  add_point(out, p, sep, 0);
  return true;
}

bool collide_wall(const ShapeInstance& a, int wall, double half_room_m, double margin_m,
                  Manifold* out) {
  out->count = 0;
  const int axis = wall / 2;
  const double sign = (wall % 2 == 0) ? -1.0 : 1.0;
  Vec3 n{};
  n[axis] = sign;
  out->normal = n;
  if (a.shape == Shape::kSphere) {
    const double sep = half_room_m - sign * a.position_m[axis] - a.radius_m;
    if (sep > margin_m) return false;
    add_point(out, a.position_m + n * (a.radius_m + 0.5 * sep), sep, 0);
    return true;
  }
  const Mat3& r = a.rotation;
  const Vec3& he = a.half_extents_m;
  for (int v = 0; v < 8; ++v) {
    const Vec3 local{(v & 1) ? he.x : -he.x, (v & 2) ? he.y : -he.y, (v & 4) ? he.z : -he.z};
    const Vec3 p = a.position_m + r * local;
    const double sep = half_room_m - sign * p[axis];
    if (sep <= margin_m) add_point(out, p + n * (0.5 * sep), sep, static_cast<std::uint16_t>(v));
  }
  return out->count > 0;
}

}  // namespace frameplan::sim::physics
