// Each bucket's bodies in index order (insertion sort; buckets hold a few bodies).

layout(local_size_x = 64) in;
void main() {
  uint b = gl_GlobalInvocationID.x;
  if (b >= u_buckets) return;
  uint begin = bucket_start[b], end = bucket_start[b + 1u];
  for (uint k = begin + 1u; k < end; ++k) {
    uint v = sorted_body[k];
    uint j = k;
    while (j > begin && sorted_body[j - 1u] > v) {
      sorted_body[j] = sorted_body[j - 1u];
      --j;
    }
    sorted_body[j] = v;
  }
}
