// Narrow phase: body i's contacts with its neighbours (27 cells, in a fixed order), the large
// list and the room's faces. A pair's manifold is computed from (lo, hi) = (min, max) by both
// bodies, so both lists hold the same data; a large static box keeps no list.

layout(local_size_x = 64) in;

// The manifold of the pair being tested: normal from the first body towards the second;
// points (xyz, separation) and the clipping polygons live in shared memory, one slice per
// invocation: llvmpipe turns dynamically indexed local arrays into select ladders, whose
// compile time grows past any frame budget.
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
