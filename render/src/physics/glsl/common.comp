// Shared declarations (after "#version" and MAX_CONTACTS, see common_source()). Bindings:
// 0 body constants, 1 body state, 2 bucket counts, 3 bucket starts, 4 bucket fill, 5 bodies
// sorted by bucket, 6 body cells, 7 contacts, 8 contact counts ([0, n): points per body, [n]:
// the overflow counter, [n + 1 + i]: body i's groups (pairs and faces) that act on it in shock
// sweeps, [2 n + 1 + i]: all its groups; masses are split by groups), 9 / 10
// Jacobi velocities (source / destination, two vec4 per body: v, w), 11 the large list.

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
