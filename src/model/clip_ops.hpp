#pragma once
// The vision towers' row-wise steps over many rows at once (clip_model_forward.cpp), shared by the CLIP
// forward and the SigLIP / deepseek-vl2 one (siglip_forward.cpp).

#include <navee/core/thread_pool.hpp>
#include <navee/model/clip_model.hpp>

#include <cstdint>

namespace navee::clip_detail {

inline constexpr int64_t kRowGrain = 16;

// y = x . W^T + b over n rows (the packed GEMM for hundreds of rows, matmul() otherwise).
void apply_linear(const ClipLinear& l, const float* x, int64_t n, float* y, GemmPrecision precision, ThreadPool& pool);
void apply_norm(const ClipNorm& norm, const float* x, int64_t n, int64_t width, float eps, float* y, ThreadPool& pool);
void apply_activation(ClipActivation act, float* x, int64_t n, int64_t width, ThreadPool& pool);

}  // namespace navee::clip_detail
