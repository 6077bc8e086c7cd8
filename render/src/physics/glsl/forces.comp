// Forces, motion bound and grid cell per body; counts bodies per bucket.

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
