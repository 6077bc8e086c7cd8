// Level off, part 2: the bounding-box rules of settings.h against every overlapping
// neighbour (from the pre-rule state), then the room; the result goes to vd (p, v).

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
