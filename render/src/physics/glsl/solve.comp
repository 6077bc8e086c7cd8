// One Jacobi sweep over body i's contacts, from the previous sweep's velocities. The points
// of one pair (a group) are solved on local copies of both bodies' velocities with split
// masses, Jacobi inside the group as well (kGroupPasses passes, impulses scaled by 1 /
// points); both bodies compute the same group identically, and body i takes the sum of the
// group's impulses at its true mass. In a shock sweep a support group acts on its upper body
// only, the lower one immovable.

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
