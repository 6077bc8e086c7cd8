
layout(local_size_x = 64) in;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  bs[i].p.xyz = vs[2u * i].xyz;
  bs[i].v.xyz = vs[2u * i + 1u].xyz;
}
