// Velocities back, positions, orientations: q' = q + h/2 (0, w) q, renormalised.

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
