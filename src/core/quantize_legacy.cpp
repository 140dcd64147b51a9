// ggml's reference quantizers (quantize_row_*_ref) for the 32-element block formats. These are the
// deterministic algorithms llama.cpp uses to make model files without an importance matrix; the float
// operations follow ggml's order so that the bytes come out identical.

#include "core/quant_rows.hpp"

#include <navee/core/dtype.hpp>

#include <algorithm>
#include <cfloat>

namespace navee::quant {

using namespace navee::blocks;

namespace {

// The element of largest magnitude, with its sign (the first one on ties). The symmetric formats map it
// to the most negative level so that the full range -8..7 (or -16..15) is used.
float signed_absmax(const float* x, int n) {
  float amax = 0.0f;
  float max = 0.0f;
  for (int j = 0; j < n; ++j) {
    if (amax < std::fabs(x[j])) {
      amax = std::fabs(x[j]);
      max = x[j];
    }
  }
  return max;
}

struct MinMax {
  float min = FLT_MAX;
  float max = -FLT_MAX;
};

MinMax min_max(const float* x, int n) {
  MinMax r;
  for (int j = 0; j < n; ++j) {
    if (x[j] < r.min) r.min = x[j];
    if (x[j] > r.max) r.max = x[j];
  }
  return r;
}

// amax as ggml's MAX macro computes it (a NaN element makes it NaN, like in ggml).
float absmax(const float* x, int n) {
  float amax = 0.0f;
  for (int j = 0; j < n; ++j) {
    const float a = std::fabs(x[j]);
    amax = amax > a ? amax : a;
  }
  return amax;
}

uint8_t clamp_level(float v, int top) {
  return static_cast<uint8_t>(std::min(top, static_cast<int>(static_cast<int8_t>(truncate_to_int(v)))));
}

}  // namespace

void quantize_q4_0(const float* src, void* dst, int64_t n) {
  auto* bytes = static_cast<unsigned char*>(dst);
  for (int64_t i = 0; i < n / QK4_0; ++i) {
    const float* x = src + i * QK4_0;
    const float d = signed_absmax(x, QK4_0) / -8;
    const float id = d != 0.0f ? 1.0f / d : 0.0f;
    block_q4_0 b{};
    b.d = f32_to_f16(d);
    for (int j = 0; j < QK4_0 / 2; ++j) {
      const uint8_t lo = clamp_level(x[j] * id + 8.5f, 15);
      const uint8_t hi = clamp_level(x[j + QK4_0 / 2] * id + 8.5f, 15);
      b.qs[j] = static_cast<uint8_t>(lo | (hi << 4));
    }
    store(bytes, i, b);
  }
}

void quantize_q4_1(const float* src, void* dst, int64_t n) {
  auto* bytes = static_cast<unsigned char*>(dst);
  for (int64_t i = 0; i < n / QK4_1; ++i) {
    const float* x = src + i * QK4_1;
    const MinMax r = min_max(x, QK4_1);
    const float d = (r.max - r.min) / ((1 << 4) - 1);
    const float id = d != 0.0f ? 1.0f / d : 0.0f;
    block_q4_1 b{};
    b.d = f32_to_f16(d);
    b.m = f32_to_f16(r.min);
    for (int j = 0; j < QK4_1 / 2; ++j) {
      const uint8_t lo = clamp_level((x[j] - r.min) * id + 0.5f, 15);
      const uint8_t hi = clamp_level((x[j + QK4_1 / 2] - r.min) * id + 0.5f, 15);
      b.qs[j] = static_cast<uint8_t>(lo | (hi << 4));
    }
    store(bytes, i, b);
  }
}

void quantize_q5_0(const float* src, void* dst, int64_t n) {
  auto* bytes = static_cast<unsigned char*>(dst);
  for (int64_t i = 0; i < n / QK5_0; ++i) {
    const float* x = src + i * QK5_0;
    const float d = signed_absmax(x, QK5_0) / -16;
    const float id = d != 0.0f ? 1.0f / d : 0.0f;
    block_q5_0 b{};
    b.d = f32_to_f16(d);
    uint32_t qh = 0;
    for (int j = 0; j < QK5_0 / 2; ++j) {
      const uint8_t lo = clamp_level(x[j] * id + 16.5f, 31);
      const uint8_t hi = clamp_level(x[j + QK5_0 / 2] * id + 16.5f, 31);
      b.qs[j] = static_cast<uint8_t>((lo & 0x0f) | ((hi & 0x0f) << 4));
      qh |= ((lo & 0x10u) >> 4) << j;
      qh |= ((hi & 0x10u) >> 4) << (j + QK5_0 / 2);
    }
    std::memcpy(b.qh, &qh, sizeof(qh));
    store(bytes, i, b);
  }
}

void quantize_q5_1(const float* src, void* dst, int64_t n) {
  auto* bytes = static_cast<unsigned char*>(dst);
  for (int64_t i = 0; i < n / QK5_1; ++i) {
    const float* x = src + i * QK5_1;
    const MinMax r = min_max(x, QK5_1);
    const float d = (r.max - r.min) / ((1 << 5) - 1);
    const float id = d != 0.0f ? 1.0f / d : 0.0f;
    block_q5_1 b{};
    b.d = f32_to_f16(d);
    b.m = f32_to_f16(r.min);
    uint32_t qh = 0;
    for (int j = 0; j < QK5_1 / 2; ++j) {
      // ggml does not clamp here: (x - min) * id + 0.5 stays below 31.5 by construction.
      const auto lo = static_cast<uint8_t>(truncate_to_int((x[j] - r.min) * id + 0.5f));
      const auto hi = static_cast<uint8_t>(truncate_to_int((x[j + QK5_1 / 2] - r.min) * id + 0.5f));
      b.qs[j] = static_cast<uint8_t>((lo & 0x0f) | ((hi & 0x0f) << 4));
      qh |= ((lo & 0x10u) >> 4) << j;
      qh |= ((hi & 0x10u) >> 4) << (j + QK5_1 / 2);
    }
    std::memcpy(b.qh, &qh, sizeof(qh));
    store(bytes, i, b);
  }
}

void quantize_q8_0(const float* src, void* dst, int64_t n) {
  auto* bytes = static_cast<unsigned char*>(dst);
  for (int64_t i = 0; i < n / QK8_0; ++i) {
    const float* x = src + i * QK8_0;
    const float d = absmax(x, QK8_0) / ((1 << 7) - 1);
    const float id = d != 0.0f ? 1.0f / d : 0.0f;
    block_q8_0 b{};
    b.d = f32_to_f16(d);
    for (int j = 0; j < QK8_0; ++j) b.qs[j] = static_cast<int8_t>(truncate_to_int(std::round(x[j] * id)));
    store(bytes, i, b);
  }
}

void quantize_q8_1(const float* src, void* dst, int64_t n) {
  auto* bytes = static_cast<unsigned char*>(dst);
  for (int64_t i = 0; i < n / QK8_1; ++i) {
    const float* x = src + i * QK8_1;
    const float d = absmax(x, QK8_1) / ((1 << 7) - 1);
    const float id = d != 0.0f ? 1.0f / d : 0.0f;
    block_q8_1 b{};
    b.d = f32_to_f16(d);
    int sum = 0;
    for (int j = 0; j < QK8_1; ++j) {
      b.qs[j] = static_cast<int8_t>(truncate_to_int(std::round(x[j] * id)));
      sum += b.qs[j];
    }
    // s = d * sum(qs) lets a Q4_1/Q5_1 dot product add the min term without touching the quants.
    b.s = f32_to_f16(static_cast<float>(sum) * d);
    store(bytes, i, b);
  }
}

}  // namespace navee::quant
