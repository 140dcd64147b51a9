// Scalar dot products: the specification every SIMD kernel is tested against. The integer arithmetic
// follows ggml's generic ggml_vec_dot_<type>_q8_<x> (ggml-cpu/quants.c) term for term; the per-block f32
// scaling is done per block here (ggml's generic K-quant code spreads it over 8 lanes; same sums).

#include "act_quant.hpp"
#include "core/quant_blocks.hpp"
#include "vec_dot_common.hpp"

#include <cstring>

namespace navee::kernels {

namespace {

using namespace navee::blocks;

float dot_f32(int64_t n, const std::byte* w, const std::byte* a) {
  const auto* x = reinterpret_cast<const float*>(w);
  const auto* y = reinterpret_cast<const float*>(a);
  double sum = 0.0;  // ggml_float
  for (int64_t i = 0; i < n; ++i) sum += static_cast<double>(x[i] * y[i]);
  return static_cast<float>(sum);
}

float dot_f16(int64_t n, const std::byte* w, const std::byte* a) {
  const auto* x = reinterpret_cast<const uint16_t*>(w);
  const auto* y = reinterpret_cast<const uint16_t*>(a);
  double sum = 0.0;
  for (int64_t i = 0; i < n; ++i) sum += static_cast<double>(half_to_float(x[i]) * half_to_float(y[i]));
  return static_cast<float>(sum);
}

float dot_bf16(int64_t n, const std::byte* w, const std::byte* a) {
  const auto* x = reinterpret_cast<const uint16_t*>(w);
  const auto* y = reinterpret_cast<const uint16_t*>(a);
  double sum = 0.0;
  for (int64_t i = 0; i < n; ++i) sum += static_cast<double>(bf16_to_float(x[i]) * bf16_to_float(y[i]));
  return static_cast<float>(sum);
}

float dot_q8_0(int64_t n, const std::byte* w, const std::byte* a) {
  const auto* x = reinterpret_cast<const block_q8_0*>(w);
  const auto* y = reinterpret_cast<const block_q8_0*>(a);
  float sum = 0.0f;
  for (int64_t i = 0; i < n / QK8_0; ++i) {
    int sumi = 0;
    for (int j = 0; j < QK8_0; ++j) sumi += x[i].qs[j] * y[i].qs[j];
    sum += static_cast<float>(sumi) * (half_to_float(x[i].d) * half_to_float(y[i].d));
  }
  return sum;
}

float dot_q4_0(int64_t n, const std::byte* w, const std::byte* a) {
  const auto* x = reinterpret_cast<const block_q4_0*>(w);
  const auto* y = reinterpret_cast<const block_q8_0*>(a);
  float sum = 0.0f;
  for (int64_t i = 0; i < n / QK4_0; ++i) {
    int sumi = 0;
    for (int j = 0; j < QK4_0 / 2; ++j) {
      const int v0 = (x[i].qs[j] & 0x0F) - 8;
      const int v1 = (x[i].qs[j] >> 4) - 8;
      sumi += v0 * y[i].qs[j] + v1 * y[i].qs[j + QK4_0 / 2];
    }
    sum += static_cast<float>(sumi) * (half_to_float(x[i].d) * half_to_float(y[i].d));
  }
  return sum;
}

float dot_q4_1(int64_t n, const std::byte* w, const std::byte* a) {
  const auto* x = reinterpret_cast<const block_q4_1*>(w);
  const auto* y = reinterpret_cast<const block_q8_1*>(a);
  float sum = 0.0f;
  for (int64_t i = 0; i < n / QK4_1; ++i) {
    int sumi = 0;
    for (int j = 0; j < QK4_1 / 2; ++j) {
      sumi += (x[i].qs[j] & 0x0F) * y[i].qs[j] + (x[i].qs[j] >> 4) * y[i].qs[j + QK4_1 / 2];
    }
    sum += (half_to_float(x[i].d) * half_to_float(y[i].d)) * static_cast<float>(sumi) +
           half_to_float(x[i].m) * half_to_float(y[i].s);
  }
  return sum;
}

float dot_q5_0(int64_t n, const std::byte* w, const std::byte* a) {
  const auto* x = reinterpret_cast<const block_q5_0*>(w);
  const auto* y = reinterpret_cast<const block_q8_0*>(a);
  float sum = 0.0f;
  for (int64_t i = 0; i < n / QK5_0; ++i) {
    uint32_t qh;
    std::memcpy(&qh, x[i].qh, sizeof(qh));
    int sumi = 0;
    for (int j = 0; j < QK5_0 / 2; ++j) {
      const int h0 = static_cast<int>(((qh >> j) << 4) & 0x10);
      const int h1 = static_cast<int>((qh >> (j + 12)) & 0x10);
      const int v0 = ((x[i].qs[j] & 0x0F) | h0) - 16;
      const int v1 = ((x[i].qs[j] >> 4) | h1) - 16;
      sumi += v0 * y[i].qs[j] + v1 * y[i].qs[j + QK5_0 / 2];
    }
    sum += static_cast<float>(sumi) * (half_to_float(x[i].d) * half_to_float(y[i].d));
  }
  return sum;
}

float dot_q5_1(int64_t n, const std::byte* w, const std::byte* a) {
  const auto* x = reinterpret_cast<const block_q5_1*>(w);
  const auto* y = reinterpret_cast<const block_q8_1*>(a);
  float sum = 0.0f;
  for (int64_t i = 0; i < n / QK5_1; ++i) {
    uint32_t qh;
    std::memcpy(&qh, x[i].qh, sizeof(qh));
    int sumi = 0;
    for (int j = 0; j < QK5_1 / 2; ++j) {
      const int h0 = static_cast<int>(((qh >> j) << 4) & 0x10);
      const int h1 = static_cast<int>((qh >> (j + 12)) & 0x10);
      sumi += ((x[i].qs[j] & 0x0F) | h0) * y[i].qs[j] + ((x[i].qs[j] >> 4) | h1) * y[i].qs[j + QK5_1 / 2];
    }
    sum += (half_to_float(x[i].d) * half_to_float(y[i].d)) * static_cast<float>(sumi) +
           half_to_float(x[i].m) * half_to_float(y[i].s);
  }
  return sum;
}

float dot_q2_K(int64_t n, const std::byte* w, const std::byte* a) {
  const auto* x = reinterpret_cast<const block_q2_K*>(w);
  const auto* y = reinterpret_cast<const block_q8_K*>(a);
  float sum = 0.0f;
  for (int64_t i = 0; i < n / QK_K; ++i) {
    const uint8_t* q2 = x[i].qs;
    const int8_t* q8 = y[i].qs;
    const uint8_t* sc = x[i].scales;
    // The mins multiply whole 16-element groups, so the activation group sums (bsums) suffice.
    int summs = 0;
    for (int j = 0; j < 16; ++j) summs += y[i].bsums[j] * (sc[j] >> 4);
    int isum = 0;
    int is = 0;
    for (int k = 0; k < QK_K / 128; ++k) {
      for (int shift = 0; shift < 8; shift += 2) {
        for (int half = 0; half < 2; ++half) {
          const int d = sc[is++] & 0xF;
          int isuml = 0;
          for (int l = 16 * half; l < 16 * half + 16; ++l) isuml += q8[l] * ((q2[l] >> shift) & 3);
          isum += d * isuml;
        }
        q8 += 32;
      }
      q2 += 32;
    }
    const float dall = y[i].d * half_to_float(x[i].d);
    const float dmin = y[i].d * half_to_float(x[i].dmin);
    sum += dall * static_cast<float>(isum) - dmin * static_cast<float>(summs);
  }
  return sum;
}

float dot_q3_K(int64_t n, const std::byte* w, const std::byte* a) {
  const auto* x = reinterpret_cast<const block_q3_K*>(w);
  const auto* y = reinterpret_cast<const block_q8_K*>(a);
  float sum = 0.0f;
  int8_t q[QK_K];
  for (int64_t i = 0; i < n / QK_K; ++i) {
    // Element values in [-4, 3]: two low bits from qs, minus 4 where the hmask bit is clear.
    const uint8_t* q3 = x[i].qs;
    int8_t* out = q;
    uint8_t m = 1;
    for (int j = 0; j < QK_K; j += 128) {
      for (int shift = 0; shift < 8; shift += 2) {
        for (int l = 0; l < 32; ++l) {
          out[l] = static_cast<int8_t>(((q3[l] >> shift) & 3) - ((x[i].hmask[l] & m) ? 0 : 4));
        }
        out += 32;
        m = static_cast<uint8_t>(m << 1);
      }
      q3 += 32;
    }
    int8_t scales[16];
    unpack_scales_q3k(x[i].scales, scales);
    int isum = 0;
    for (int j = 0; j < 16; ++j) {
      int s = 0;
      for (int l = 0; l < 16; ++l) s += y[i].qs[16 * j + l] * q[16 * j + l];
      isum += scales[j] * s;
    }
    sum += half_to_float(x[i].d) * y[i].d * static_cast<float>(isum);
  }
  return sum;
}

// Q4_K and Q5_K share the scale/min handling; `bits5` adds the fifth bit from qh.
template <bool bits5>
float dot_q45_K(int64_t n, const std::byte* w, const std::byte* a) {
  using Block = std::conditional_t<bits5, block_q5_K, block_q4_K>;
  const auto* x = reinterpret_cast<const Block*>(w);
  const auto* y = reinterpret_cast<const block_q8_K*>(a);
  float sum = 0.0f;
  for (int64_t i = 0; i < n / QK_K; ++i) {
    uint8_t sm[16];
    unpack_scales_k4(x[i].scales, sm);
    int summs = 0;
    for (int j = 0; j < 16; ++j) summs += y[i].bsums[j] * sm[8 + j / 2];
    int isum = 0;
    const uint8_t* q4 = x[i].qs;
    const int8_t* q8 = y[i].qs;
    for (int j = 0; j < QK_K / 64; ++j) {
      int s_lo = 0, s_hi = 0;
      for (int l = 0; l < 32; ++l) {
        int lo = q4[l] & 0xF, hi = q4[l] >> 4;
        if constexpr (bits5) {
          lo += (x[i].qh[l] & (1u << (2 * j))) ? 16 : 0;
          hi += (x[i].qh[l] & (1u << (2 * j + 1))) ? 16 : 0;
        }
        s_lo += lo * q8[l];
        s_hi += hi * q8[l + 32];
      }
      isum += sm[2 * j] * s_lo + sm[2 * j + 1] * s_hi;
      q4 += 32;
      q8 += 64;
    }
    const float d = half_to_float(x[i].d) * y[i].d;
    const float dmin = half_to_float(x[i].dmin) * y[i].d;
    sum += d * static_cast<float>(isum) - dmin * static_cast<float>(summs);
  }
  return sum;
}

float dot_q6_K(int64_t n, const std::byte* w, const std::byte* a) {
  const auto* x = reinterpret_cast<const block_q6_K*>(w);
  const auto* y = reinterpret_cast<const block_q8_K*>(a);
  float sum = 0.0f;
  int8_t q[QK_K];
  for (int64_t i = 0; i < n / QK_K; ++i) {
    const uint8_t* ql = x[i].ql;
    const uint8_t* qh = x[i].qh;
    for (int j = 0; j < QK_K; j += 128) {
      for (int l = 0; l < 32; ++l) {
        q[j + l + 0] = static_cast<int8_t>(((ql[l] & 0xF) | (((qh[l] >> 0) & 3) << 4)) - 32);
        q[j + l + 32] = static_cast<int8_t>(((ql[l + 32] & 0xF) | (((qh[l] >> 2) & 3) << 4)) - 32);
        q[j + l + 64] = static_cast<int8_t>(((ql[l] >> 4) | (((qh[l] >> 4) & 3) << 4)) - 32);
        q[j + l + 96] = static_cast<int8_t>(((ql[l + 32] >> 4) | (((qh[l] >> 6) & 3) << 4)) - 32);
      }
      ql += 64;
      qh += 32;
    }
    int isum = 0;
    for (int j = 0; j < 16; ++j) {
      int s = 0;
      for (int l = 0; l < 16; ++l) s += y[i].qs[16 * j + l] * q[16 * j + l];
      isum += x[i].scales[j] * s;
    }
    sum += half_to_float(x[i].d) * y[i].d * static_cast<float>(isum);
  }
  return sum;
}

}  // namespace

void register_scalar_kernels(DType type, TypeKernels& out) {
  switch (type) {
    case DType::F32: out = {DType::F32, act_quant_f32_copy, tile_from_dot<dot_f32>}; break;
    case DType::F16: out = {DType::F16, act_quant_f16_scalar, tile_from_dot<dot_f16>}; break;
    case DType::BF16: out = {DType::BF16, act_quant_bf16_scalar, tile_from_dot<dot_bf16>}; break;
    case DType::Q8_0: out = {DType::Q8_0, act_quant_q8_0_scalar, tile_from_dot<dot_q8_0>}; break;
    case DType::Q4_0: out = {DType::Q8_0, act_quant_q8_0_scalar, tile_from_dot<dot_q4_0>}; break;
    case DType::Q5_0: out = {DType::Q8_0, act_quant_q8_0_scalar, tile_from_dot<dot_q5_0>}; break;
    case DType::Q4_1: out = {DType::Q8_1, act_quant_q8_1_scalar, tile_from_dot<dot_q4_1>}; break;
    case DType::Q5_1: out = {DType::Q8_1, act_quant_q8_1_scalar, tile_from_dot<dot_q5_1>}; break;
    case DType::Q2_K: out = {DType::Q8_K, act_quant_q8_K_scalar, tile_from_dot<dot_q2_K>}; break;
    case DType::Q3_K: out = {DType::Q8_K, act_quant_q8_K_scalar, tile_from_dot<dot_q3_K>}; break;
    case DType::Q4_K: out = {DType::Q8_K, act_quant_q8_K_scalar, tile_from_dot<dot_q45_K<false>>}; break;
    case DType::Q5_K: out = {DType::Q8_K, act_quant_q8_K_scalar, tile_from_dot<dot_q45_K<true>>}; break;
    case DType::Q6_K: out = {DType::Q8_K, act_quant_q8_K_scalar, tile_from_dot<dot_q6_K>}; break;
    default: break;
  }
}

}  // namespace navee::kernels
