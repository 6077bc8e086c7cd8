#include "frameplan/render/physics/gpu_world.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>

#include "../compute_program.h"
#include "../gl_functions.h"
#include "frameplan/render/platform.h"

namespace frameplan::render::physics {
namespace {

namespace sph = sim::physics;

constexpr std::size_t kLocal = 64;
constexpr std::size_t kScanLocal = 1024;
constexpr int kBodyConstVec4 = 4;
constexpr int kBodyStateVec4 = 5;
constexpr int kContactVec4 = 8;

// Shared declarations (after "#version" and MAX_CONTACTS, see common_source()). Bindings:
// 0 body constants, 1 body state, 2 bucket counts, 3 bucket starts, 4 bucket fill, 5 bodies
// sorted by bucket, 6 body cells, 7 contacts, 8 contact counts ([0, n): points per body, [n]:
// the overflow counter, [n + 1 + i]: body i's groups (pairs and faces) that act on it in shock
// sweeps, [2 n + 1 + i]: all its groups; masses are split by groups), 9 / 10
// Jacobi velocities (source / destination, two vec4 per body: v, w), 11 the large list.
constexpr const char* kCommon = R"glsl(
// a: radius (bounding radius of a box), inverse mass, inverse inertia (spheres), restitution
// b: mu_s, mu_k, shape (0 sphere, 1 box), large (1: static box on the large list)
// c: half extents (boxes); d: inverse inertia in the body frame (boxes)
struct BodyConst { vec4 a; vec4 b; vec4 c; vec4 d; };
// v0: velocity before forces, w = motion bound; q: orientation (x, y, z, w)
struct BodyState { vec4 p; vec4 v; vec4 w; vec4 v0; vec4 q; };
struct Contact {
  vec4 n_sep;  // unit normal from lo towards hi (into the wall), separation
  vec4 ra;     // contact point - lo's centre; w: restitution of a bouncing contact (0: none)
  vec4 rb;     // contact point - hi's centre (0 for a wall); w: its rebound impulse e ln
  vec4 t1;     // first tangent (the second is n x t1)
  vec4 lam;    // accumulated impulses: normal, t1, t2
  ivec4 ids;   // lo, hi (hi < 0: wall -1 - face), lower body of a support contact (0 none, 1 lo,
               // 2 hi), size of the group (on its first contact)
  vec4 par;    // effective masses n, t1, t2 (both bodies, mass split), target normal velocity
  vec4 shk;    // effective masses in shock sweeps (support: the upper body alone), friction coefficient
};
layout(std430, binding = 0) readonly buffer Consts { BodyConst bc[]; };
layout(std430, binding = 1) buffer States { BodyState bs[]; };
layout(std430, binding = 2) buffer Counts { uint bucket_count[]; };
layout(std430, binding = 3) buffer Starts { uint bucket_start[]; };
layout(std430, binding = 4) buffer Fill { uint bucket_fill[]; };
layout(std430, binding = 5) buffer Sorted { uint sorted_body[]; };
layout(std430, binding = 6) buffer Cells { ivec4 body_cell[]; };
layout(std430, binding = 7) buffer Contacts { Contact contacts[]; };
layout(std430, binding = 8) buffer ContactCounts { uint contact_count[]; };
layout(std430, binding = 9) readonly buffer VelSrc { vec4 vs[]; };
layout(std430, binding = 10) writeonly buffer VelDst { vec4 vd[]; };
layout(std430, binding = 11) readonly buffer Large { uint large_body[]; };
uniform uint u_n;
uniform uint u_buckets;   // power of two
uniform float u_h;
uniform vec3 u_gravity;
uniform vec3 u_up;        // -gravity / |gravity|, 0 without gravity
uniform float u_half;
uniform float u_cell;
uniform int u_cells;      // per axis
uniform float u_rmax;
uniform float u_slop;
uniform uint u_spec;      // speculative contacts
uniform float u_beta;
uniform float u_bounce;
uniform float u_static_speed;
uniform uint u_walls;
uniform uint u_large;     // bodies on the large list
uniform uint u_shock;     // this sweep is a shock-propagation sweep
uniform uint u_rest;      // bit 0: the last two-sided sweep (keeps the rebound impulses e ln),
                          // bit 1: the last sweep (applies them)

ivec3 cell_of(vec3 p) {
  return clamp(ivec3(floor((p + vec3(u_half)) / u_cell)), ivec3(0), ivec3(u_cells - 1));
}
uint bucket_of(ivec3 c) {
  uint h = uint(c.x) * 73856093u ^ uint(c.y) * 19349663u ^ uint(c.z) * 83492791u;
  return h & (u_buckets - 1u);
}
// Body i at p: its grid cell and bucket, counted in the bucket (the sort's first pass).
void enter_grid(uint i, vec3 p) {
  ivec3 c = cell_of(p);
  uint b = bucket_of(c);
  body_cell[i] = ivec4(c, int(b));
  atomicAdd(bucket_count[b], 1u);
}
vec3 face_normal(int f) {
  vec3 n = vec3(0.0);
  n[f / 2] = (f % 2 == 0) ? -1.0 : 1.0;
  return n;
}
bool is_box(uint j) { return HAS_BOXES != 0 && bc[j].b.z != 0.0; }
bool is_large(uint j) { return HAS_BOXES != 0 && bc[j].b.w != 0.0; }
// Body to world; the columns are the body's axes.
mat3 rot_of(vec4 q) {
  float x = q.x, y = q.y, z = q.z, w = q.w;
  return mat3(vec3(1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z), 2.0 * (x * z - w * y)),
              vec3(2.0 * (x * y - w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + w * x)),
              vec3(2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)));
}
// Inverse inertia in world space: a matrix when there are boxes, a scalar for spheres only.
#if HAS_BOXES
#define INV_I mat3
INV_I inv_inertia(uint j) {
  if (!is_box(j)) return mat3(bc[j].a.z);
  mat3 r = rot_of(bs[j].q);
  vec3 d = bc[j].d.xyz;
  return r * mat3(vec3(d.x, 0.0, 0.0), vec3(0.0, d.y, 0.0), vec3(0.0, 0.0, d.z)) * transpose(r);
}
#else
#define INV_I float
INV_I inv_inertia(uint j) { return bc[j].a.z; }
#endif
// Half extents of the world-space bounding box.
vec3 aabb_ext(uint j) {
  if (!is_box(j)) return vec3(bc[j].a.x);
  mat3 r = rot_of(bs[j].q);
  vec3 he = bc[j].c.xyz;
  return abs(r[0]) * he.x + abs(r[1]) * he.y + abs(r[2]) * he.z;
}
)glsl";

// Forces, motion bound and grid cell per body; counts bodies per bucket.
constexpr const char* kForces = R"glsl(
layout(local_size_x = 64) in;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  BodyState s = bs[i];
  float inv_m = bc[i].a.y;
  s.v0 = vec4(s.v.xyz, 0.0);
  if (inv_m > 0.0) s.v.xyz += u_gravity * u_h;
  float speed = length(s.v.xyz);
  if (is_box(i)) speed += length(s.w.xyz) * bc[i].a.x;  // a box's corners sweep too
  s.v0.w = u_spec != 0u ? speed * u_h : 0.0;
  bs[i] = s;
  enter_grid(i, s.p.xyz);
}
)glsl";

// Exclusive prefix sum of the bucket counts, one work group.
constexpr const char* kScan = R"glsl(
layout(local_size_x = 1024) in;
shared uint partial[1024];
void main() {
  uint t = gl_LocalInvocationID.x;
  uint per = (u_buckets + 1023u) / 1024u;
  uint begin = min(t * per, u_buckets), end = min(begin + per, u_buckets);
  uint sum = 0u;
  for (uint k = begin; k < end; ++k) sum += bucket_count[k];
  partial[t] = sum;
  barrier();
  for (uint off = 1u; off < 1024u; off <<= 1) {
    uint add = t >= off ? partial[t - off] : 0u;
    barrier();
    partial[t] += add;
    barrier();
  }
  uint run = partial[t] - sum;  // exclusive
  for (uint k = begin; k < end; ++k) {
    bucket_start[k] = run;
    run += bucket_count[k];
  }
  if (t == 1023u) bucket_start[u_buckets] = partial[t];
}
)glsl";

constexpr const char* kScatter = R"glsl(
layout(local_size_x = 64) in;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  uint b = uint(body_cell[i].w);
  sorted_body[bucket_start[b] + atomicAdd(bucket_fill[b], 1u)] = i;
}
)glsl";

// Each bucket's bodies in index order (insertion sort; buckets hold a few bodies).
constexpr const char* kSortBuckets = R"glsl(
layout(local_size_x = 64) in;
void main() {
  uint b = gl_GlobalInvocationID.x;
  if (b >= u_buckets) return;
  uint begin = bucket_start[b], end = bucket_start[b + 1u];
  for (uint k = begin + 1u; k < end; ++k) {
    uint v = sorted_body[k];
    uint j = k;
    while (j > begin && sorted_body[j - 1u] > v) {
      sorted_body[j] = sorted_body[j - 1u];
      --j;
    }
    sorted_body[j] = v;
  }
}
)glsl";

// Narrow phase: body i's contacts with its neighbours (27 cells, in a fixed order), the large
// list and the room's faces. A pair's manifold is computed from (lo, hi) = (min, max) by both
// bodies, so both lists hold the same data; a large static box keeps no list.
constexpr const char* kContacts = R"glsl(
layout(local_size_x = 64) in;

// The manifold of the pair being tested: normal from the first body towards the second;
// points (xyz, separation) and the clipping polygons live in shared memory, one slice per
// invocation: llvmpipe turns dynamically indexed local arrays into select ladders, which
// made this shader take 17 s to compile.
vec3 g_n;
int g_count;
shared vec4 s_man[64 * 8];
shared vec4 s_poly[64 * 16];  // two polygons of up to 8 corners (clipping ping-pongs)
uint man_base() { return gl_LocalInvocationIndex * 8u; }
uint poly_base() { return gl_LocalInvocationIndex * 16u; }

#if HAS_BOXES
void m_add(vec3 p, float sep) {
  if (g_count < 8) {
    s_man[man_base() + uint(g_count)] = vec4(p, sep);
    ++g_count;
  }
}
vec4 man_point(int k) { return s_man[man_base() + uint(k)]; }
#else
vec4 g_point;  // spheres only: one point per pair, kept in a register
void m_add(vec3 p, float sep) {
  g_point = vec4(p, sep);
  g_count = 1;
}
vec4 man_point(int k) { return g_point; }
#endif

// At most four points spanning the largest area: the deepest, the farthest from it, the
// largest triangle with those two on either side (collision.cpp's selection).
void reduce_to_four() {
  if (g_count <= 4) return;
  uint mb = man_base();
  int a = 0;
  for (int k = 1; k < g_count; ++k) if (s_man[mb + uint(k)].w < s_man[mb + uint(a)].w) a = k;
  vec3 pa = s_man[mb + uint(a)].xyz;
  int b = a == 0 ? 1 : 0;
  float best = -1.0;
  for (int k = 0; k < g_count; ++k) {
    vec3 d = s_man[mb + uint(k)].xyz - pa;
    if (dot(d, d) > best) { best = dot(d, d); b = k; }
  }
  vec3 pb = s_man[mb + uint(b)].xyz;
  int c = -1, d = -1;
  float ca = 0.0, da = 0.0;
  for (int k = 0; k < g_count; ++k) {
    if (k == a || k == b) continue;
    float s = dot(cross(pb - pa, s_man[mb + uint(k)].xyz - pa), g_n);
    if (c < 0 || s > ca) { ca = s; c = k; }
    if (d < 0 || s < da) { da = s; d = k; }
  }
  vec4 va = s_man[mb + uint(a)], vb = s_man[mb + uint(b)];
  vec4 vc = s_man[mb + uint(max(c, 0))], vd = s_man[mb + uint(max(d, 0))];
  s_man[mb] = va;
  s_man[mb + 1u] = vb;
  g_count = 2;
  if (c >= 0) s_man[mb + uint(g_count++)] = vc;
  if (d >= 0 && d != c) s_man[mb + uint(g_count++)] = vd;
}

bool sphere_sphere(uint a, uint b, float margin) {
  vec3 d = bs[b].p.xyz - bs[a].p.xyz;
  float dist = length(d);
  float sep = dist - bc[a].a.x - bc[b].a.x;
  if (sep >= margin) return false;
  g_n = dist > 1e-12 ? d / dist : vec3(0.0, 1.0, 0.0);
  m_add(bs[a].p.xyz + g_n * (bc[a].a.x + 0.5 * sep), sep);
  return true;
}

// Sphere s against box b; normal from the box towards the sphere.
bool sphere_box(uint s, uint b, float margin, out vec3 normal, out vec3 point, out float sep) {
  mat3 r = rot_of(bs[b].q);
  vec3 local = transpose(r) * (bs[s].p.xyz - bs[b].p.xyz);
  vec3 he = bc[b].c.xyz;
  float rs = bc[s].a.x;
  vec3 q = clamp(local, -he, he);
  vec3 d = local - q;
  float d2 = dot(d, d);
  vec3 nl = vec3(0.0);
  vec3 box_point = q;
  normal = vec3(0.0, 1.0, 0.0);
  point = vec3(0.0);
  if (d2 > 1e-12) {
    float dist = sqrt(d2);
    sep = dist - rs;
    if (sep > margin) return false;
    nl = d / dist;
  } else {  // centre inside the box: leave through the nearest face
    int axis = 0;
    float best = he.x - abs(local.x);
    for (int k = 1; k < 3; ++k) {
      float pen = he[k] - abs(local[k]);
      if (pen < best) { best = pen; axis = k; }
    }
    nl[axis] = local[axis] >= 0.0 ? 1.0 : -1.0;
    box_point[axis] = nl[axis] * he[axis];
    sep = -best - rs;
  }
  vec3 sphere_point = local - nl * rs;
  normal = r * nl;
  point = bs[b].p.xyz + r * ((box_point + sphere_point) * 0.5);
  return true;
}

float projected_radius(mat3 r, vec3 he, vec3 l) {
  return he.x * abs(dot(r[0], l)) + he.y * abs(dot(r[1], l)) + he.z * abs(dot(r[2], l));
}

// Clips the polygon in half `from` of s_poly to dot(p, pn) <= off, into the other half.
int clip_poly(uint from, int n, vec3 pn, float off) {
  uint src = poly_base() + from * 8u, dst = poly_base() + (1u - from) * 8u;
  int m = 0;
  for (int i = 0; i < n; ++i) {
    vec3 p = s_poly[src + uint(i)].xyz;
    vec3 q = s_poly[src + uint((i + 1) % n)].xyz;
    float dp = dot(p, pn) - off, dq = dot(q, pn) - off;
    if (dp <= 0.0 && m < 8) s_poly[dst + uint(m++)] = vec4(p, 0.0);
    if (((dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0)) && m < 8) {
      s_poly[dst + uint(m++)] = vec4(p + (q - p) * (dp / (dp - dq)), 0.0);
    }
  }
  return m;
}

// Face manifold: reference box (rc, rr, rhe), face `axis` with normal n (towards the incident
// box), incident box (icc, ir, ihe).
void face_contact(vec3 rc, mat3 rr, vec3 rhe, int axis, vec3 n, vec3 icc, mat3 ir, vec3 ihe, float margin) {
  vec3 face_c = rc + n * rhe[axis];
  int u = (axis + 1) % 3, v = (axis + 2) % 3;
  int j = 0;
  float best = -1.0;
  for (int k = 0; k < 3; ++k) {
    float d = abs(dot(ir[k], n));
    if (d > best) { best = d; j = k; }
  }
  float sgn = dot(ir[j], n) > 0.0 ? -1.0 : 1.0;
  vec3 ic = icc + ir[j] * (sgn * ihe[j]);
  int k1 = (j + 1) % 3, k2 = (j + 2) % 3;
  vec3 e1 = ir[k1] * ihe[k1], e2 = ir[k2] * ihe[k2];
  uint pb = poly_base();
  s_poly[pb] = vec4(ic + e1 + e2, 0.0);
  s_poly[pb + 1u] = vec4(ic - e1 + e2, 0.0);
  s_poly[pb + 2u] = vec4(ic - e1 - e2, 0.0);
  s_poly[pb + 3u] = vec4(ic + e1 - e2, 0.0);
  int np = 4;
  for (int plane = 0; plane < 4; ++plane) {  // +u, -u, +v, -v side planes of the reference face
    vec3 dir = rr[plane < 2 ? u : v] * ((plane & 1) == 0 ? 1.0 : -1.0);
    np = clip_poly(uint(plane & 1), np, dir, dot(dir, face_c) + rhe[plane < 2 ? u : v]);
  }
  g_n = n;
  for (int k = 0; k < np; ++k) {  // four clips: the result is back in half 0
    vec3 corner = s_poly[pb + uint(k)].xyz;
    float sep = dot(corner - face_c, n);
    if (sep > margin) continue;
    vec3 p = corner - n * (0.5 * sep);
    bool duplicate = false;  // clipping nearly equal faces yields near-coincident points
    for (int q = 0; q < g_count && !duplicate; ++q) {
      vec3 d = s_man[man_base() + uint(q)].xyz - p;
      duplicate = dot(d, d) < 1e-8;
    }
    if (!duplicate) m_add(p, sep);
  }
  reduce_to_four();
}

bool box_box(uint ia, uint ib, float margin) {
  vec3 ac = bs[ia].p.xyz, bcn = bs[ib].p.xyz;
  mat3 ar = rot_of(bs[ia].q), br = rot_of(bs[ib].q);
  vec3 ahe = bc[ia].c.xyz, bhe = bc[ib].c.xyz;
  vec3 t = bcn - ac;
  float fa_sep = -1e30, fb_sep = -1e30, e_sep = -1e30;
  int fa = 0, fb = 0, ei = 0, ej = 0;
  vec3 e_axis = vec3(0.0);
  for (int i = 0; i < 3; ++i) {
    float s = abs(dot(t, ar[i])) - ahe[i] - projected_radius(br, bhe, ar[i]);
    if (s > margin) return false;
    if (s > fa_sep) { fa_sep = s; fa = i; }
  }
  for (int i = 0; i < 3; ++i) {
    float s = abs(dot(t, br[i])) - bhe[i] - projected_radius(ar, ahe, br[i]);
    if (s > margin) return false;
    if (s > fb_sep) { fb_sep = s; fb = i; }
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      vec3 l = cross(ar[i], br[j]);
      float len = length(l);
      if (len < 1e-3) continue;  // near-parallel edges: the face axes cover them
      l /= len;
      float s = abs(dot(t, l)) - projected_radius(ar, ahe, l) - projected_radius(br, bhe, l);
      if (s > margin) return false;
      if (s > e_sep) { e_sep = s; ei = i; ej = j; e_axis = l; }
    }
  }
  const float kRel = 0.95, kAbs = 0.01;  // hysteresis towards face axes (and towards A)
  float face_sep = max(fa_sep, fb_sep);
  float tol = kAbs * min(min(ahe.x, ahe.y), min(ahe.z, bhe.x));
  bool edge_wins = face_sep < 0.0 ? (e_sep > kRel * face_sep + tol && e_sep > face_sep + 1e-6) : e_sep > face_sep + tol;
  if (edge_wins) {
    vec3 l = dot(e_axis, t) < 0.0 ? -e_axis : e_axis;
    vec3 pa = ac, pb = bcn;
    for (int k = 0; k < 3; ++k) {
      if (k != ei) pa += ar[k] * ((dot(ar[k], l) >= 0.0 ? 1.0 : -1.0) * ahe[k]);
      if (k != ej) pb += br[k] * ((dot(br[k], l) >= 0.0 ? -1.0 : 1.0) * bhe[k]);
    }
    vec3 da = ar[ei], db = br[ej];
    vec3 r = pa - pb;
    float c = dot(da, db);
    float denom = 1.0 - c * c;
    float sa = 0.0;
    if (denom > 1e-6) sa = clamp((c * dot(db, r) - dot(da, r)) / denom, -ahe[ei], ahe[ei]);
    float sb = clamp(dot(db, r) + c * sa, -bhe[ej], bhe[ej]);
    g_n = l;
    m_add((pa + da * sa + pb + db * sb) * 0.5, e_sep);
    return true;
  }
  // Reference face on B (its normal from B towards A) only when B's is clearly better.
  bool b_ref = fa_sep < 0.0 ? (fb_sep > kRel * fa_sep + tol && fb_sep > fa_sep + 1e-6) : fb_sep > fa_sep + tol;
  vec3 n = b_ref ? (dot(t, br[fb]) > 0.0 ? -br[fb] : br[fb]) : (dot(t, ar[fa]) >= 0.0 ? ar[fa] : -ar[fa]);
  face_contact(b_ref ? bcn : ac, b_ref ? br : ar, b_ref ? bhe : ahe, b_ref ? fb : fa, n, b_ref ? ac : bcn,
               b_ref ? ar : br, b_ref ? ahe : bhe, margin);
  g_n = b_ref ? -n : n;
  return g_count > 0;
}

bool collide_pair(uint lo, uint hi, float margin) {
  g_count = 0;
  bool blo = is_box(lo), bhi = is_box(hi);
  if (!blo && !bhi) return sphere_sphere(lo, hi, margin);
  if (blo && bhi) return box_box(lo, hi, margin);
  vec3 n, p;
  float sep;
  if (!sphere_box(blo ? hi : lo, blo ? lo : hi, margin, n, p, sep)) return false;
  g_n = blo ? n : -n;  // sphere_box's normal points from the box to the sphere
  m_add(p, sep);
  return true;
}

uint count = 0u, dropped = 0u, groups = 0u, shock_groups = 0u;

// Stores the manifold (g_*) of the pair (lo, hi) as one group of consecutive contacts.
void emit_group(uint i, uint first, int lo, int hi) {
  int lower = 0;
  if (hi >= 0 && bc[lo].a.y > 0.0 && bc[hi].a.y > 0.0 && abs(dot(g_n, u_up)) > 0.7) {
    lower = dot(bs[lo].p.xyz, u_up) < dot(bs[hi].p.xyz, u_up) ? 1 : 2;
  }
  uint stored = 0u;
  for (int k = 0; k < g_count; ++k) {
    if (count == uint(MAX_CONTACTS)) { ++dropped; continue; }
    vec4 pt = man_point(k);
    // A sphere's offset lies exactly along the normal (no spurious torque from rounding).
    vec3 ra = is_box(uint(lo)) ? pt.xyz - bs[lo].p.xyz : g_n * (bc[lo].a.x + 0.5 * pt.w);
    vec3 rb = hi < 0 ? vec3(0.0) : (is_box(uint(hi)) ? pt.xyz - bs[hi].p.xyz : -g_n * (bc[hi].a.x + 0.5 * pt.w));
    contacts[first + count] = Contact(vec4(g_n, pt.w), vec4(ra, 0.0), vec4(rb, 0.0), vec4(0.0), vec4(0.0),
                                      ivec4(lo, hi, lower, 0), vec4(0.0), vec4(0.0));
    ++count;
    ++stored;
  }
  if (stored == 0u) return;
  contacts[first + count - stored].ids.w = int(stored);
  ++groups;
  if (!((lower == 1 && int(i) == lo) || (lower == 2 && int(i) == hi))) ++shock_groups;
}

void pair(uint i, uint j, uint first, float margin) {
  uint lo = min(i, j), hi = max(i, j);
  float reach = bc[lo].a.x + bc[hi].a.x + margin;
  vec3 d = bs[hi].p.xyz - bs[lo].p.xyz;
  if (dot(d, d) >= reach * reach) return;
  if (collide_pair(lo, hi, margin)) emit_group(i, first, int(lo), int(hi));
}

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  uint first = i * uint(MAX_CONTACTS);
  if (is_large(i)) {
    contact_count[i] = 0u;
    contact_count[u_n + 1u + i] = 0u;
    contact_count[2u * u_n + 1u + i] = 0u;
    return;
  }
  vec3 pi = bs[i].p.xyz;
  float ri = bc[i].a.x;
  bool dynamic = bc[i].a.y > 0.0;
  ivec3 ci = body_cell[i].xyz;
  // Candidates: the 27 cells in a fixed order, then (dynamic bodies) the large list. One loop
  // with one call of the narrow phase: the shader compiler inlines every call and unrolls
  // loops of constant trip count, so nested cell loops would copy the narrow phase 27 times.
  int sources = dynamic && u_large > 0u ? 28 : 27;
  for (int src = 0; src < sources; ++src) {
    uint begin = 0u, end = u_large;
    ivec3 c = ci + ivec3(src % 3 - 1, (src / 3) % 3 - 1, src / 9 - 1);
    if (src < 27) {
      if (any(lessThan(c, ivec3(0))) || any(greaterThanEqual(c, ivec3(u_cells)))) continue;
      uint b = bucket_of(c);
      begin = bucket_start[b];
      end = bucket_start[b + 1u];
    }
    for (uint k = begin; k < end; ++k) {
      uint j;
      float margin;
      if (src < 27) {
        j = sorted_body[k];
        if (j == i || body_cell[j].xyz != c || is_large(j)) continue;
        if (!dynamic && bc[j].a.y == 0.0) continue;  // static against static
        margin = u_slop + min(bs[min(i, j)].v0.w, u_rmax) + min(bs[max(i, j)].v0.w, u_rmax);
      } else {
        j = large_body[k];
        margin = u_slop + bs[i].v0.w;
      }
      pair(i, j, first, margin);
    }
  }
  if (u_walls != 0u && dynamic) {
    float wall_margin = u_slop + bs[i].v0.w;
    bool box = is_box(i);
    mat3 r = rot_of(bs[i].q);
    vec3 he = bc[i].c.xyz;
    for (int f = 0; f < 6; ++f) {
      vec3 n = face_normal(f);
      float sep = u_half - ri - dot(pi, n);
      if (sep >= wall_margin) continue;
      g_count = 0;
      g_n = n;
      if (!box) {
        m_add(pi + n * (ri + 0.5 * sep), sep);
      } else {
        for (int v = 0; v < 8; ++v) {
          vec3 local = vec3((v & 1) != 0 ? he.x : -he.x, (v & 2) != 0 ? he.y : -he.y, (v & 4) != 0 ? he.z : -he.z);
          vec3 p = pi + r * local;
          float s = u_half - dot(p, n);
          if (s < wall_margin) m_add(p + n * (0.5 * s), s);
        }
        reduce_to_four();
      }
      emit_group(i, first, int(i), -1 - f);
    }
  }
  contact_count[i] = count;
  contact_count[u_n + 1u + i] = shock_groups;
  contact_count[2u * u_n + 1u + i] = groups;
  if (dropped > 0u) atomicAdd(contact_count[u_n], dropped);
}
)glsl";

// Effective masses (mass splitting), targets, friction; seeds the Jacobi velocities.
constexpr const char* kPrepare = R"glsl(
layout(local_size_x = 64) in;
vec3 any_perpendicular(vec3 n) {
  return normalize(abs(n.x) < 0.57 ? cross(n, vec3(1.0, 0.0, 0.0)) : cross(n, vec3(0.0, 1.0, 0.0)));
}
float part(float inv_m, INV_I inv_i, vec3 r, vec3 dir) {
  vec3 rn = cross(r, dir);
  return inv_m + dot(rn, inv_i * rn);
}
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  uint first = i * uint(MAX_CONTACTS);
  for (uint k = 0u; k < contact_count[i]; ++k) {
    Contact c = contacts[first + k];
    int lo = c.ids.x, hi = c.ids.y, lower = c.ids.z;
    vec3 n = c.n_sep.xyz;
    float sep = c.n_sep.w;
    vec3 ra = c.ra.xyz, rb = c.rb.xyz;
    float wl = bc[lo].a.y;
    float cl = float(contact_count[2u * u_n + 1u + uint(lo)]), sl = float(contact_count[u_n + 1u + uint(lo)]);
    INV_I il = inv_inertia(uint(lo));
    vec3 rel = -(bs[lo].v.xyz + cross(bs[lo].w.xyz, ra));
    vec3 pre = -(bs[lo].v0.xyz + cross(bs[lo].w.xyz, ra));
    float wh = 0.0, ch = 0.0, sh = 0.0;
    INV_I ih = INV_I(0.0);
    float mus = bc[lo].b.x, muk = bc[lo].b.y, e = bc[lo].a.w;
    if (hi >= 0) {
      wh = bc[hi].a.y;
      ch = float(contact_count[2u * u_n + 1u + uint(hi)]);
      sh = float(contact_count[u_n + 1u + uint(hi)]);
      ih = inv_inertia(uint(hi));
      rel += bs[hi].v.xyz + cross(bs[hi].w.xyz, rb);
      pre += bs[hi].v0.xyz + cross(bs[hi].w.xyz, rb);
      mus = sqrt(mus * bc[hi].b.x);
      muk = sqrt(muk * bc[hi].b.y);
      e = max(e, bc[hi].a.w);
    }
    float vn0 = dot(rel, n);
    vec3 vt = rel - n * vn0;
    float vt_len = length(vt);
    vec3 t1 = vt_len > 1e-6 ? vt / vt_len : any_perpendicular(n);
    vec3 dirs[3] = vec3[3](n, t1, cross(n, t1));
    vec3 both, upper;
    for (int d = 0; d < 3; ++d) {
      float kl = part(wl, il, ra, dirs[d]);
      float kh = hi >= 0 ? part(wh, ih, rb, dirs[d]) : 0.0;
      float k2 = cl * kl + ch * kh;
      // Shock sweeps: each body's mass split among the contacts that act on it there.
      float ku = lower == 1 ? sh * kh : (lower == 2 ? sl * kl : sl * kl + sh * kh);
      both[d] = k2 > 0.0 ? 1.0 / k2 : 0.0;
      upper[d] = ku > 0.0 ? 1.0 / ku : 0.0;
    }
    float pre_vn = dot(pre, n);
    float pre_vt = length(pre - n * pre_vn);
    bool bounce = pre_vn < -u_bounce && vn0 < 0.0;
    // Restitution by Poisson's hypothesis, as on the CPU: the sweeps solve the compression
    // (the contact stops closing, friction bounded by that impulse), the last sweep adds e
    // times the compression impulse along the normal. (A rebound target -e vn0 in the sweeps
    // let friction act through the rebound too: sliding impacts stuck and boxes kept about half
    // the CPU's spin.)
    float target = 0.0, rest = 0.0;
    if (sep > 0.0) {
      target = -sep / u_h;
      if (bounce && vn0 * u_h + sep < 0.0) {  // it hits within this sub-step
        target = 0.0;
        rest = e;
      }
    } else {
      rest = bounce ? e : 0.0;
      // No push out of a bouncing contact: the rebound does it (the CPU pushes by
      // pseudo-velocities, which leave the velocities as they are).
      if (sep < -u_slop && rest == 0.0) target = u_beta * (-sep - u_slop) / u_h;
    }
    c.ra.w = rest;
    c.rb.w = 0.0;
    c.t1 = vec4(t1, 0.0);
    c.lam = vec4(0.0);
    c.par = vec4(both, target);
    c.shk = vec4(upper, pre_vt < u_static_speed ? mus : muk);
    contacts[first + k] = c;
  }
  vd[2u * i] = vec4(bs[i].v.xyz, 0.0);
  vd[2u * i + 1u] = vec4(bs[i].w.xyz, 0.0);
}
)glsl";

// One Jacobi sweep over body i's contacts, from the previous sweep's velocities. The points
// of one pair (a group) are solved on local copies of both bodies' velocities with split
// masses, Jacobi inside the group as well (kGroupPasses passes, impulses scaled by 1 /
// points); both bodies compute the same group identically, and body i takes the sum of the
// group's impulses at its true mass. In a shock sweep a support group acts on its upper body
// only, the lower one immovable.
constexpr const char* kSolve = R"glsl(
layout(local_size_x = 64) in;
const int kGroupPasses = 4;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  uint first = i * uint(MAX_CONTACTS);
  uint cnt = contact_count[i];
  float inv_m = bc[i].a.y;
  INV_I inv_i = inv_inertia(i);
  bool shock = u_shock != 0u;
  uint split = shock ? u_n + 1u : 2u * u_n + 1u;  // group counts: shock sweeps / plain sweeps
  vec3 dv = vec3(0.0), dw = vec3(0.0);
  uint k = 0u;
  while (k < cnt) {
    ivec4 ids = contacts[first + k].ids;
    int lo = ids.x, hi = ids.y, lower = ids.z;
    uint end = k + uint(ids.w);  // a group's first contact holds its size
    bool i_lo = int(i) == lo;
    bool one_sided = shock && lower != 0;
    if (one_sided && ((lower == 1) == i_lo)) {  // the lower body gets no reaction
      // ... but its share of the rebound, kept by both bodies in the last two-sided sweep.
      for (uint q = k; q < end && (u_rest & 2u) != 0u; ++q) {
        vec4 ns = contacts[first + q].n_sep;
        vec3 pr = ns.xyz * contacts[first + q].rb.w;
#if HAS_BOXES
        vec3 r = i_lo ? contacts[first + q].ra.xyz : contacts[first + q].rb.xyz;
#else
        vec3 r = i_lo ? ns.xyz * (bc[lo].a.x + 0.5 * ns.w) : -ns.xyz * (bc[hi].a.x + 0.5 * ns.w);
#endif
        dv += (i_lo ? -pr : pr) * inv_m;
        dw += inv_i * cross(r, i_lo ? -pr : pr);
      }
      k = end;
      continue;
    }
    float cl = float(contact_count[split + uint(lo)]);
    float wl = bc[lo].a.y * cl;
    INV_I il = inv_inertia(uint(lo)) * cl;
    if (one_sided && lower == 1) { wl = 0.0; il = INV_I(0.0); }
    vec3 vlo = vs[2 * lo].xyz, wlo = vs[2 * lo + 1].xyz;
    vec3 vhi = vec3(0.0), whi = vec3(0.0);
    float wh = 0.0;
    INV_I ih = INV_I(0.0);
    if (hi >= 0) {
      float ch = float(contact_count[split + uint(hi)]);
      wh = bc[hi].a.y * ch;
      ih = inv_inertia(uint(hi)) * ch;
      if (one_sided && lower == 2) { wh = 0.0; ih = INV_I(0.0); }
      vhi = vs[2 * hi].xyz;
      whi = vs[2 * hi + 1].xyz;
    }
    // Jacobi inside the group too (symmetric: no bias from the points' order), each point's
    // impulse scaled by 1 / points (the group's share split once more), several passes.
    float relax = 1.0 / float(end - k);
    int passes = end - k > 1u ? kGroupPasses : 1;
    for (int pass = 0; pass < passes; ++pass) {
      vec3 dvlo = vec3(0.0), dwlo = vec3(0.0), dvhi = vec3(0.0), dwhi = vec3(0.0);
      for (uint q = k; q < end; ++q) {
#if HAS_BOXES
        Contact c = contacts[first + q];
        vec3 n = c.n_sep.xyz;
        vec3 ra = c.ra.xyz, rb = c.rb.xyz;
        vec3 rel = -(vlo + cross(wlo, ra));
        if (hi >= 0) rel += vhi + cross(whi, rb);
        vec3 m = (shock ? c.shk.xyz : c.par.xyz) * relax;
        vec3 t1 = c.t1.xyz, t2 = cross(n, t1);
        float vn = dot(rel, n);
        float ln = max(c.lam.x - m.x * (vn - c.par.w), 0.0);
        vec2 lt = c.lam.yz - m.yz * vec2(dot(rel, t1), dot(rel, t2));
        float limit = c.shk.w * ln;
        float mag = length(lt);
        if (mag > limit) lt *= mag > 0.0 ? limit / mag : 0.0;
        vec3 dp = n * (ln - c.lam.x) + t1 * (lt.x - c.lam.y) + t2 * (lt.y - c.lam.z);
        contacts[first + q].lam = vec4(ln, lt, 0.0);
        float rest = c.ra.w, rebound = c.rb.w;
#else
        // Spheres only: the offsets lie along the normal and the tangent mass is the same in
        // every direction, so friction is one 3-D impulse (lam.yzw) and the contact's
        // offsets and tangent are not read (the sphere path's memory traffic stays as it was).
        vec4 ns = contacts[first + q].n_sep, lam = contacts[first + q].lam;
        vec4 par = contacts[first + q].par, shk = contacts[first + q].shk;
        vec3 n = ns.xyz;
        vec3 ra = n * (bc[lo].a.x + 0.5 * ns.w);
        vec3 rb = hi >= 0 ? -n * (bc[hi].a.x + 0.5 * ns.w) : vec3(0.0);
        vec3 rel = -(vlo + cross(wlo, ra));
        if (hi >= 0) rel += vhi + cross(whi, rb);
        vec3 m = (shock ? shk.xyz : par.xyz) * relax;
        float vn = dot(rel, n);
        float ln = max(lam.x - m.x * (vn - par.w), 0.0);
        vec3 lt = lam.yzw - m.y * (rel - n * vn);
        float limit = shk.w * ln;
        float mag = length(lt);
        if (mag > limit) lt *= mag > 0.0 ? limit / mag : 0.0;
        vec3 dp = n * (ln - lam.x) + (lt - lam.yzw);
        contacts[first + q].lam = vec4(ln, lt);
        float rest = 0.0, rebound = 0.0;
        if (u_rest != 0u && pass == passes - 1) {
          rest = contacts[first + q].ra.w;
          rebound = contacts[first + q].rb.w;
        }
#endif
        dvlo -= dp * wl;
        dwlo -= il * cross(ra, dp);
        dvhi += dp * wh;
        dwhi += ih * cross(rb, dp);
        if (u_rest != 0u && pass == passes - 1) {
          if ((u_rest & 1u) != 0u) {  // both bodies keep the same rebound impulse
            rebound = rest * ln;
            contacts[first + q].rb.w = rebound;
          }
          if ((u_rest & 2u) != 0u) dp += n * rebound;  // body i only: no pass follows
        }
        if (i_lo) {
          dv -= dp * inv_m;
          dw -= inv_i * cross(ra, dp);
        } else {
          dv += dp * inv_m;
          dw += inv_i * cross(rb, dp);
        }
      }
      vlo += dvlo;
      wlo += dwlo;
      vhi += dvhi;
      whi += dwhi;
    }
    k = end;
  }
  vd[2u * i] = vs[2u * i] + vec4(dv, 0.0);
  vd[2u * i + 1u] = vs[2u * i + 1u] + vec4(dw, 0.0);
}
)glsl";

// Velocities back, positions, orientations: q' = q + h/2 (0, w) q, renormalised.
constexpr const char* kIntegrate = R"glsl(
layout(local_size_x = 64) in;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  if (bc[i].a.y == 0.0) return;
  BodyState s = bs[i];
  s.v.xyz = vs[2u * i].xyz;
  s.w.xyz = vs[2u * i + 1u].xyz;
  s.p.xyz += s.v.xyz * u_h;
  vec3 o = s.w.xyz * (0.5 * u_h);
  vec4 q = s.q;
  vec4 q1 = vec4(q.x + o.x * q.w + o.y * q.z - o.z * q.y,
                 q.y - o.x * q.z + o.y * q.w + o.z * q.x,
                 q.z + o.x * q.y - o.y * q.x + o.z * q.w,
                 q.w - o.x * q.x - o.y * q.y - o.z * q.z);
  s.q = q1 * inversesqrt(dot(q1, q1));
  bs[i] = s;
}
)glsl";

// Level off, part 1: kinematic move (gravity, position += velocity dt), then the grid.
constexpr const char* kOffMove = R"glsl(
layout(local_size_x = 64) in;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  BodyState s = bs[i];
  if (bc[i].a.y > 0.0) {
    s.v.xyz += u_gravity * u_h;
    s.p.xyz += s.v.xyz * u_h;
  }
  bs[i] = s;
  enter_grid(i, s.p.xyz);
}
)glsl";

// Level off, part 2: the bounding-box rules of settings.h against every overlapping
// neighbour (from the pre-rule state), then the room; the result goes to vd (p, v).
constexpr const char* kOffRules = R"glsl(
layout(local_size_x = 64) in;
vec3 dp = vec3(0.0), dvel = vec3(0.0);
uint touching = 0u;
void rule(uint i, uint j, vec3 p, vec3 v, vec3 ei) {
  vec3 pj = bs[j].p.xyz;
  vec3 ej = aabb_ext(j);
  vec3 ov = min(p + ei, pj + ej) - max(p - ei, pj - ej);
  if (any(lessThanEqual(ov, vec3(0.0)))) return;
  int axis = ov.x <= ov.y && ov.x <= ov.z ? 0 : (ov.y <= ov.z ? 1 : 2);
  float dir = pj[axis] >= p[axis] ? 1.0 : -1.0;  // from i towards j
  float e = max(bc[i].a.w, bc[j].a.w);
  ++touching;
  if (bc[j].a.y > 0.0) {
    dp[axis] -= dir * 0.5 * ov[axis];
    float vj = bs[j].v[axis];
    if ((v[axis] - vj) * dir > 0.0) {
      float u = 0.5 * (v[axis] + vj);
      dvel[axis] += (u - e * (v[axis] - u)) - v[axis];
    }
  } else {
    dp[axis] -= dir * ov[axis];
    if (v[axis] * dir > 0.0) dvel[axis] += -e * v[axis] - v[axis];
  }
}
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  vec3 p = bs[i].p.xyz, v = bs[i].v.xyz;
  if (bc[i].a.y > 0.0) {
    vec3 ei = aabb_ext(i);
    ivec3 ci = body_cell[i].xyz;
    for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      ivec3 c = ci + ivec3(dx, dy, dz);
      if (any(lessThan(c, ivec3(0))) || any(greaterThanEqual(c, ivec3(u_cells)))) continue;
      uint b = bucket_of(c);
      for (uint k = bucket_start[b]; k < bucket_start[b + 1u]; ++k) {
        uint j = sorted_body[k];
        if (j == i || body_cell[j].xyz != c || is_large(j)) continue;
        rule(i, j, p, v, ei);
      }
    }
    for (uint k = 0u; k < u_large; ++k) rule(i, large_body[k], p, v, ei);
    p += dp;
    v += dvel;
    if (u_walls != 0u) {
      float e = bc[i].a.w;
      for (int a = 0; a < 3; ++a) {
        if (p[a] - ei[a] < -u_half) {
          p[a] += -u_half - (p[a] - ei[a]);
          if (v[a] < 0.0) v[a] = -e * v[a];
          ++touching;
        } else if (p[a] + ei[a] > u_half) {
          p[a] -= p[a] + ei[a] - u_half;
          if (v[a] > 0.0) v[a] = -e * v[a];
          ++touching;
        }
      }
    }
  }
  contact_count[i] = touching;
  vd[2u * i] = vec4(p, 0.0);
  vd[2u * i + 1u] = vec4(v, 0.0);
}
)glsl";

constexpr const char* kOffCommit = R"glsl(
layout(local_size_x = 64) in;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  bs[i].p.xyz = vs[2u * i].xyz;
  bs[i].v.xyz = vs[2u * i + 1u].xyz;
}
)glsl";

enum Kernel { kKForces, kKScan, kKScatter, kKSort, kKContacts, kKPrepare, kKSolve, kKIntegrate, kKOffMove, kKOffRules,
              kKOffCommit, kKernelCount };

struct Float4 {
  float x, y, z, w;
};

// HAS_BOXES 0 compiles every box path out: llvmpipe runs both sides of a branch that
// differs between lanes, so sphere-only scenes would otherwise pay for the box code.
std::string common_source(bool has_boxes) {
  return "#version 430 core\n#define MAX_CONTACTS " + std::to_string(kGpuMaxContactsPerBody) +
         "\n#define HAS_BOXES " + (has_boxes ? "1" : "0") + "\n" + kCommon;
}

}  // namespace

struct GpuWorld::Impl {
  Platform* platform = nullptr;
  sph::PhysicsSettings s;
  sph::LevelPlan plan;
  GpuWorldOptions options;
  std::size_t n = 0;
  std::size_t buckets = 1024;
  std::size_t large_count = 0;
  int cells = 1;
  float cell = 1.0f, rmax = 0.0f;
  double time = 0.0;
  GpuWorkCounters counters;
  std::vector<double> mass;
  std::vector<sim::Vec3> inertia;  // body frame, principal
  std::vector<std::uint8_t> large;
  GLuint programs[kKernelCount] = {};
  // Buffers at the bindings of kCommon.
  enum { kConsts, kStates, kCounts, kStarts, kFill, kSorted, kCells, kContacts, kContactCounts, kVelA, kVelB,
         kLarge, kBufferCount };
  GLuint buffers[kBufferCount] = {};

  const gl::Functions& gl() const { return platform->gl(); }

  void set_uniforms(GLuint program, double h) const {
    const gl::Functions& g = gl();
    auto u1ui = [&](const char* name, GLuint v) {
      const GLint l = g.GetUniformLocation(program, name);
      if (l >= 0) g.Uniform1ui(l, v);
    };
    auto u1f = [&](const char* name, double v) {
      const GLint l = g.GetUniformLocation(program, name);
      if (l >= 0) g.Uniform1f(l, static_cast<float>(v));
    };
    auto u3f = [&](const char* name, const sim::Vec3& v) {
      const GLint l = g.GetUniformLocation(program, name);
      if (l >= 0) g.Uniform3f(l, static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z));
    };
    u1ui("u_n", static_cast<GLuint>(n));
    u1ui("u_buckets", static_cast<GLuint>(buckets));
    u1f("u_h", h);
    u3f("u_gravity", s.gravity_mps2);
    const double g_len = length(s.gravity_mps2);
    u3f("u_up", g_len > 0.0 ? s.gravity_mps2 * (-1.0 / g_len) : sim::Vec3{});
    u1f("u_half", 0.5 * s.room_size_m);
    u1f("u_cell", cell);
    const GLint lc = g.GetUniformLocation(program, "u_cells");
    if (lc >= 0) g.Uniform1i(lc, cells);
    u1f("u_rmax", rmax);
    u1f("u_slop", s.linear_slop_m);
    u1ui("u_spec", plan.speculative_contacts ? 1u : 0u);
    u1f("u_beta", s.position_correction);
    u1f("u_bounce", s.bounce_threshold_mps);
    u1f("u_static_speed", s.static_friction_speed_mps);
    u1ui("u_walls", s.room_walls ? 1u : 0u);
    u1ui("u_large", static_cast<GLuint>(large_count));
    u1ui("u_shock", 0u);
    u1ui("u_rest", 0u);
  }

  // Uniform values live in the program objects: all are set once (set_uniforms), the
  // sub-step length only when it changes, the shock flag per sweep.
  GLint h_location[kKernelCount] = {};
  double last_h[kKernelCount] = {};
  GLint shock_location = -1;
  bool last_shock = false;
  GLint rest_location = -1;
  GLuint last_rest = 0;

  void dispatch(Kernel k, std::size_t items, std::size_t local, double h) {
    const gl::Functions& g = gl();
    g.UseProgram(programs[k]);
    if (h != last_h[k] && h_location[k] >= 0) {
      g.Uniform1f(h_location[k], static_cast<float>(h));
      last_h[k] = h;
    }
    g.DispatchCompute(groups_for(items, local), 1, 1);
    g.MemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    ++counters.dispatches;
  }

  void set_shock(bool on) {
    if (on == last_shock || shock_location < 0) return;
    const gl::Functions& g = gl();
    g.UseProgram(programs[kKSolve]);
    g.Uniform1ui(shock_location, on ? 1u : 0u);
    last_shock = on;
  }

  void set_rest(GLuint bits) {
    if (bits == last_rest || rest_location < 0) return;
    const gl::Functions& g = gl();
    g.UseProgram(programs[kKSolve]);
    g.Uniform1ui(rest_location, bits);
    last_rest = bits;
  }

  void bind_velocities(bool a_is_source) const {
    const gl::Functions& g = gl();
    g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 9, buffers[a_is_source ? kVelA : kVelB]);
    g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 10, buffers[a_is_source ? kVelB : kVelA]);
  }

  void bind_all() const {
    const gl::Functions& g = gl();
    for (int b = 0; b < kVelA; ++b) g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, static_cast<GLuint>(b), buffers[b]);
    g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 11, buffers[kLarge]);
  }

  void clear_grid() const {
    const gl::Functions& g = gl();
    for (int b : {kCounts, kFill}) {
      g.BindBuffer(GL_SHADER_STORAGE_BUFFER, buffers[b]);
      g.ClearBufferData(GL_SHADER_STORAGE_BUFFER, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, nullptr);
    }
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, buffers[kContactCounts]);
    g.ClearBufferData(GL_SHADER_STORAGE_BUFFER, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, nullptr);
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
  }

  void build_grid(double h) {
    dispatch(kKScan, kScanLocal, kScanLocal, h);
    dispatch(kKScatter, n, kLocal, h);
    dispatch(kKSort, buckets, kLocal, h);
  }

  void substep(double h) {
    clear_grid();
    bind_all();
    dispatch(kKForces, n, kLocal, h);
    build_grid(h);
    dispatch(kKContacts, n, kLocal, h);
    bind_velocities(false);  // prepare writes the seed velocities into A (binding 10)
    dispatch(kKPrepare, n, kLocal, h);
    // Shock sweeps: the second half of the iterations, as on the CPU (world.cpp).
    const int iters = plan.velocity_iterations;
    const bool shock = options.shock_propagation && length(s.gravity_mps2) > 0.0 && iters > 1;
    const int shock_from = iters - std::max(1, iters / 2);
    // The rebound impulses: kept in the last two-sided sweep, applied in the last sweep.
    const int last_two_sided = shock ? shock_from - 1 : iters - 1;
    bool a_source = true;
    for (int it = 0; it < iters; ++it) {
      set_shock(shock && it >= shock_from);
      set_rest((it == last_two_sided ? 1u : 0u) | (it == iters - 1 ? 2u : 0u));
      bind_velocities(a_source);
      dispatch(kKSolve, n, kLocal, h);
      a_source = !a_source;
    }
    bind_velocities(a_source);
    dispatch(kKIntegrate, n, kLocal, h);
    counters.body_updates += n;
    ++counters.substeps;
  }

  void off_step(double dt) {
    clear_grid();
    bind_all();
    dispatch(kKOffMove, n, kLocal, dt);
    build_grid(dt);
    bind_velocities(false);
    dispatch(kKOffRules, n, kLocal, dt);
    bind_velocities(true);
    dispatch(kKOffCommit, n, kLocal, dt);
    counters.body_updates += n;
    ++counters.substeps;
  }

  std::vector<float> read_floats(int buffer, std::size_t floats) const {
    std::vector<float> raw(floats);
    if (floats > 0) {
      platform->make_current();
      const gl::Functions& g = gl();
      g.BindBuffer(GL_SHADER_STORAGE_BUFFER, buffers[buffer]);
      g.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, static_cast<GLsizeiptr>(raw.size() * sizeof(float)), raw.data());
      g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    }
    return raw;
  }

  std::vector<Float4> state_field(std::size_t which) const {
    const std::vector<float> raw = read_floats(kStates, n * 4 * kBodyStateVec4);
    std::vector<Float4> out(n);
    for (std::size_t i = 0; i < n; ++i) {
      const float* f = raw.data() + i * 4 * kBodyStateVec4 + 4 * which;
      out[i] = {f[0], f[1], f[2], f[3]};
    }
    return out;
  }

  std::vector<sim::Vec3> state_vec(std::size_t which) const {
    const std::vector<Float4> v = state_field(which);
    std::vector<sim::Vec3> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = {v[i].x, v[i].y, v[i].z};
    return out;
  }

  std::vector<std::uint32_t> contact_counts() const {
    std::vector<std::uint32_t> c(3 * n + 1, 0);
    platform->make_current();
    const gl::Functions& g = gl();
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, buffers[kContactCounts]);
    g.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, static_cast<GLsizeiptr>(c.size() * sizeof(std::uint32_t)), c.data());
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    return c;
  }
};

GpuWorld::GpuWorld(Platform& platform, const sph::PhysicsSettings& settings, const std::vector<sph::BodyDesc>& bodies,
                   const GpuWorldOptions& options)
    : impl_(std::make_unique<Impl>()) {
  settings.check();
  Impl& m = *impl_;
  m.platform = &platform;
  m.s = settings;
  m.plan = sph::plan_for(settings.level);
  m.options = options;
  m.n = bodies.size();
  const double half = 0.5 * settings.room_size_m;
  std::vector<Float4> consts(kBodyConstVec4 * m.n), states(kBodyStateVec4 * m.n);
  std::vector<double> bound(m.n);
  double r_dynamic = 0.0;
  for (std::size_t i = 0; i < m.n; ++i) {
    const sph::BodyDesc& b = bodies[i];
    const std::string problems = b.validate();
    if (!problems.empty()) throw std::invalid_argument("gpu physics body " + std::to_string(i) + ": " + problems);
    if (settings.room_walls) {
      for (int a = 0; a < 3; ++a) {
        if (std::fabs(b.position_m[a]) > half) {
          std::ostringstream msg;
          msg << "gpu physics body " << i << ": position_m (" << b.position_m.x << ", " << b.position_m.y << ", "
              << b.position_m.z << ") lies outside the room of edge " << settings.room_size_m;
          throw std::invalid_argument(msg.str());
        }
      }
    }
    bound[i] = b.shape == sph::Shape::kSphere ? b.radius_m : length(b.half_extents_m);
    if (b.mass_kg > 0.0) r_dynamic = std::max(r_dynamic, bound[i]);
  }
  double rmax = 0.0;
  std::vector<GLuint> large_list;
  for (std::size_t i = 0; i < m.n; ++i) {
    const sph::BodyDesc& b = bodies[i];
    const bool stat = b.mass_kg == 0.0;
    const bool box = b.shape == sph::Shape::kBox;
    // Static boxes larger than every dynamic body stay out of the grid (walls, ramps).
    const bool is_large = stat && box && bound[i] > r_dynamic;
    m.large.push_back(is_large ? 1 : 0);
    if (is_large) {
      large_list.push_back(static_cast<GLuint>(i));
    } else {
      rmax = std::max(rmax, bound[i]);
    }
    const sim::Vec3 he = b.half_extents_m;
    sim::Vec3 inertia;
    if (box) {
      inertia = {b.mass_kg * (he.y * he.y + he.z * he.z) / 3.0, b.mass_kg * (he.x * he.x + he.z * he.z) / 3.0,
                 b.mass_kg * (he.x * he.x + he.y * he.y) / 3.0};
    } else {
      const double is = 0.4 * b.mass_kg * b.radius_m * b.radius_m;
      inertia = {is, is, is};
    }
    m.mass.push_back(b.mass_kg);
    m.inertia.push_back(inertia);
    auto f = [](double v) { return static_cast<float>(v); };
    auto inv = [&](double v) { return stat ? 0.0f : f(1.0 / v); };
    consts[kBodyConstVec4 * i] = {f(bound[i]), inv(b.mass_kg), box ? 0.0f : inv(inertia.x), f(b.material.restitution)};
    consts[kBodyConstVec4 * i + 1] = {f(b.material.static_friction), f(b.material.kinetic_friction), box ? 1.0f : 0.0f,
                                      is_large ? 1.0f : 0.0f};
    consts[kBodyConstVec4 * i + 2] = {box ? f(he.x) : 0.0f, box ? f(he.y) : 0.0f, box ? f(he.z) : 0.0f, 0.0f};
    consts[kBodyConstVec4 * i + 3] = {box ? inv(inertia.x) : 0.0f, box ? inv(inertia.y) : 0.0f,
                                      box ? inv(inertia.z) : 0.0f, 0.0f};
    const sim::Vec3 v = stat ? sim::Vec3{} : b.velocity_mps;
    const sim::Vec3 w = stat ? sim::Vec3{} : b.angular_velocity_radps;
    const sim::Quat q = normalized(b.orientation);
    states[kBodyStateVec4 * i] = {f(b.position_m.x), f(b.position_m.y), f(b.position_m.z), 0.0f};
    states[kBodyStateVec4 * i + 1] = {f(v.x), f(v.y), f(v.z), 0.0f};
    states[kBodyStateVec4 * i + 2] = {f(w.x), f(w.y), f(w.z), 0.0f};
    states[kBodyStateVec4 * i + 3] = {0.0f, 0.0f, 0.0f, 0.0f};
    states[kBodyStateVec4 * i + 4] = {f(q.x), f(q.y), f(q.z), f(q.w)};
  }
  m.large_count = large_list.size();
  m.rmax = static_cast<float>(rmax);
  m.cell = static_cast<float>(4.0 * std::max(rmax, 1e-3) + 2.0 * settings.linear_slop_m);
  m.cells = std::max(1, static_cast<int>(std::ceil(settings.room_size_m / m.cell)));
  m.buckets = gpu_grid_buckets(m.n);

  platform.make_current();
  const gl::Functions& g = platform.gl();
  const char* sources[kKernelCount] = {kForces, kScan,      kScatter,  kSortBuckets, kContacts, kPrepare,
                                       kSolve,  kIntegrate, kOffMove,  kOffRules,    kOffCommit};
  const char* names[kKernelCount] = {"physics forces",    "physics scan",      "physics scatter",  "physics sort",
                                     "physics contacts",  "physics prepare",   "physics solve",    "physics integrate",
                                     "physics off move",  "physics off rules", "physics off commit"};
  const bool has_boxes = std::any_of(bodies.begin(), bodies.end(),
                                     [](const sph::BodyDesc& b) { return b.shape == sph::Shape::kBox; });
  const std::string common = common_source(has_boxes);
  try {
    for (int k = 0; k < kKernelCount; ++k) {
      const std::string src = common + sources[k];
      m.programs[k] = build_compute_program(g, src.c_str(), names[k]);
    }
  } catch (...) {
    for (GLuint p : m.programs) {
      if (p != 0) g.DeleteProgram(p);
    }
    throw;
  }
  for (int k = 0; k < kKernelCount; ++k) {
    g.UseProgram(m.programs[k]);
    m.set_uniforms(m.programs[k], 0.0);
    m.h_location[k] = g.GetUniformLocation(m.programs[k], "u_h");
  }
  m.shock_location = g.GetUniformLocation(m.programs[kKSolve], "u_shock");
  m.rest_location = g.GetUniformLocation(m.programs[kKSolve], "u_rest");
  g.UseProgram(0);
  g.GenBuffers(Impl::kBufferCount, m.buffers);
  const std::size_t nb = std::max<std::size_t>(m.n, 1);
  auto alloc = [&](int b, std::size_t bytes, const void* data) {
    g.BindBuffer(GL_SHADER_STORAGE_BUFFER, m.buffers[b]);
    g.BufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(bytes), data, GL_DYNAMIC_COPY);
  };
  alloc(Impl::kConsts, nb * kBodyConstVec4 * sizeof(Float4), m.n ? consts.data() : nullptr);
  alloc(Impl::kStates, nb * kBodyStateVec4 * sizeof(Float4), m.n ? states.data() : nullptr);
  alloc(Impl::kCounts, m.buckets * 4, nullptr);
  alloc(Impl::kStarts, (m.buckets + 1) * 4, nullptr);
  alloc(Impl::kFill, m.buckets * 4, nullptr);
  alloc(Impl::kSorted, nb * 4, nullptr);
  alloc(Impl::kCells, nb * 16, nullptr);
  alloc(Impl::kContacts, nb * kGpuMaxContactsPerBody * kContactVec4 * sizeof(Float4), nullptr);
  alloc(Impl::kContactCounts, (3 * nb + 1) * 4, nullptr);
  alloc(Impl::kVelA, nb * 32, nullptr);
  alloc(Impl::kVelB, nb * 32, nullptr);
  large_list.push_back(0);  // never empty
  alloc(Impl::kLarge, large_list.size() * sizeof(GLuint), large_list.data());
  g.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
  m.clear_grid();
  if (g.GetError() != GL_NO_ERROR) throw std::runtime_error("gpu physics: cannot allocate storage");
}

GpuWorld::~GpuWorld() {
  Impl& m = *impl_;
  m.platform->make_current();
  const gl::Functions& g = m.gl();
  g.DeleteBuffers(Impl::kBufferCount, m.buffers);
  for (GLuint p : m.programs) g.DeleteProgram(p);
}

void GpuWorld::step(double dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) {
    throw std::invalid_argument("gpu physics step: dt must be finite and positive, got " + std::to_string(dt_s));
  }
  Impl& m = *impl_;
  if (m.n > 0) {
    m.platform->make_current();
    if (m.plan.newtonian) {
      const double h = dt_s / m.plan.substeps;
      for (int k = 0; k < m.plan.substeps; ++k) m.substep(h);
    } else {
      m.off_step(dt_s);
    }
    m.gl().UseProgram(0);
  }
  m.time += dt_s;
  ++m.counters.steps;
}

void GpuWorld::finish() const {
  impl_->platform->make_current();
  impl_->gl().Finish();
}

std::size_t GpuWorld::body_count() const { return impl_->n; }
std::vector<sim::Vec3> GpuWorld::positions() const { return impl_->state_vec(0); }
std::vector<sim::Vec3> GpuWorld::velocities() const { return impl_->state_vec(1); }
std::vector<sim::Vec3> GpuWorld::angular_velocities() const { return impl_->state_vec(2); }
std::vector<sim::Quat> GpuWorld::orientations() const {
  const std::vector<Float4> q = impl_->state_field(4);
  std::vector<sim::Quat> out(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) out[i] = {q[i].w, q[i].x, q[i].y, q[i].z};
  return out;
}

double GpuWorld::kinetic_energy_j() const {
  const Impl& m = *impl_;
  const std::vector<sim::Vec3> v = velocities(), w = angular_velocities();
  const std::vector<sim::Quat> q = orientations();
  double e = 0.0;
  for (std::size_t i = 0; i < m.n; ++i) {
    if (m.mass[i] == 0.0) continue;
    const sim::Vec3 wl = q[i].to_mat3().transpose_times(w[i]);  // body frame
    const sim::Vec3& in = m.inertia[i];
    e += 0.5 * m.mass[i] * dot(v[i], v[i]) + 0.5 * (in.x * wl.x * wl.x + in.y * wl.y * wl.y + in.z * wl.z * wl.z);
  }
  return e;
}

std::size_t GpuWorld::contact_count() const {
  if (impl_->n == 0) return 0;
  const std::vector<std::uint32_t> c = impl_->contact_counts();
  std::size_t sum = 0;
  for (std::size_t i = 0; i < impl_->n; ++i) sum += c[i];
  return sum;
}
std::size_t GpuWorld::overflowed_contacts() const {
  if (impl_->n == 0) return 0;
  return impl_->contact_counts()[impl_->n];
}

std::vector<GpuContact> GpuWorld::contacts() const {
  const Impl& m = *impl_;
  std::vector<GpuContact> out;
  if (m.n == 0 || !m.plan.newtonian) return out;
  const std::vector<std::uint32_t> counts = m.contact_counts();
  const std::size_t per_body = static_cast<std::size_t>(kGpuMaxContactsPerBody) * kContactVec4 * 4;
  const std::vector<float> raw = m.read_floats(Impl::kContacts, m.n * per_body);
  for (std::size_t i = 0; i < m.n; ++i) {
    for (std::uint32_t k = 0; k < counts[i]; ++k) {
      const float* f = raw.data() + i * per_body + k * kContactVec4 * 4;
      std::int32_t ids[4];
      std::memcpy(ids, f + 20, sizeof(ids));
      const auto lo = static_cast<std::size_t>(ids[0]);
      // Each pair once: from the lower body's list, or the only list there is (large bodies).
      if (lo != i && !m.large[lo]) continue;
      GpuContact c;
      c.body_a = static_cast<std::uint32_t>(ids[0]);
      c.body_b = ids[1];
      c.normal = {f[0], f[1], f[2]};
      c.separation_m = f[3];
      c.offset_a_m = {f[4], f[5], f[6]};
      out.push_back(c);
    }
  }
  return out;
}

double GpuWorld::time_s() const { return impl_->time; }
const sph::PhysicsSettings& GpuWorld::settings() const { return impl_->s; }
const GpuWorkCounters& GpuWorld::counters() const { return impl_->counters; }

}  // namespace frameplan::render::physics
