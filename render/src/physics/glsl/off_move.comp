// Level off, part 1: kinematic move (gravity, position += velocity dt), then the grid.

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
