// Effective masses (mass splitting), targets, friction; seeds the Jacobi velocities.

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
