#pragma once
// Internal: the per-ISA entry points behind include/navee/kernels/ops.hpp. Each ISA file fills one
// OpsTable; ops_dispatch.cpp picks the table for active_isa() on every call (cheap: a switch), so
// force_isa() takes effect immediately, as the tests need.

#include <navee/kernels/cpu_features.hpp>

#include <cstdint>

namespace navee::ops_detail {

struct OpsTable {
  void (*rms_norm)(const float* x, const float* weight, int64_t n, float eps, float* out);
  void (*softmax)(float* x, int64_t n);
  void (*swiglu)(const float* gate, const float* up, int64_t n, float* out);
  void (*add)(const float* a, const float* b, int64_t n, float* out);
  // Attention building blocks. k and v point at the first cache row of one KV head; consecutive
  // positions are `stride` floats apart (the cache interleaves KV heads).
  // out[j] = scale * dot(q, k + j*stride) for j < n
  void (*scores)(const float* q, const float* k, int64_t stride, int64_t n, int head_dim, float scale,
                 float* out);
  // out[d] += sum_j p[j] * v[j*stride + d]   (accumulates, so a row can be summed tile by tile)
  void (*weighted_sum)(const float* p, const float* v, int64_t stride, int64_t n, int head_dim, float* out);
};

OpsTable scalar_ops();
#if defined(__x86_64__)
OpsTable avx2_ops();
OpsTable avx512_ops();
#endif
#if defined(__aarch64__)
OpsTable neon_ops();
#endif

// The table for `isa` (falls back to scalar for an ISA this build has no code for).
OpsTable ops_for(Isa isa);

}  // namespace navee::ops_detail
