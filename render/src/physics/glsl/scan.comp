// Exclusive prefix sum of the bucket counts, one work group.

layout(local_size_x = 1024) in;
shared uint partial[1024];
void main() {
  uint t = gl_LocalInvocationID.x;
  uint per = (u_buckets + 1023u) / 1024u;
  uint begin = min(t * per, u_buckets), end = min(begin + per, u_buckets);
  uint sum = 0u;
  for (uint k = begin; k < end; ++k) sum += bucket_count[k];
  partial[t] = sum;
  barrier();
  for (uint off = 1u; off < 1024u; off <<= 1) {
    uint add = t >= off ? partial[t - off] : 0u;
    barrier();
    partial[t] += add;
    barrier();
  }
  uint run = partial[t] - sum;  // exclusive
  for (uint k = begin; k < end; ++k) {
    bucket_start[k] = run;
    run += bucket_count[k];
  }
  if (t == 1023u) bucket_start[u_buckets] = partial[t];
}
