
layout(local_size_x = 64) in;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_n) return;
  uint b = uint(body_cell[i].w);
  sorted_body[bucket_start[b] + atomicAdd(bucket_fill[b], 1u)] = i;
}
