// Tiled full attention (include/navee/kernels/attention_tiled.hpp). Per head: K packed transposed once
// ([hd][NR] per NR positions); then per block of about kQueryRows queries:
//   Q block packed ([hd][MR] per panel);
//   per tile of kTile positions: S = Q K^T (micro-kernel, kc = hd);
//   online softmax over S -> P packed [position][MR]; O = alpha O + P V (micro-kernel, kc = positions,
//   V read in place: its rows are already [position][dim]);
//   out = O / l.
#include <navee/core/error.hpp>
#include <navee/kernels/attention_tiled.hpp>

#include "kernels/gemm_kernel.hpp"

#include <algorithm>
#include <limits>
#include <vector>

namespace navee {

namespace {

constexpr int64_t kTile = 64;         // positions per K/V tile (a multiple of every NR)
constexpr int64_t kQueryRows = 48;    // about this many queries per work item (rounded to panels)

}  // namespace

void attention_tiled(const float* q, const float* k, const float* v, float* out, const AttentionShape& s,
                     ThreadPool& pool) {
  const kernels::GemmKernels* kp = kernels::gemm_kernels_active();
  if (kp == nullptr || !kernels::attention_tiled_fits(*kp, s)) {
    attention(q, k, v, out, s, pool);
    return;
  }
  kernels::attention_tiled_with(*kp, q, k, v, out, s, pool);
}

namespace kernels {

bool attention_tiled_fits(const GemmKernels& k, const AttentionShape& s) {
  return !s.causal && s.head_dim > 0 && kTile % k.nr == 0;
}

void attention_tiled_with(const GemmKernels& kn, const float* q, const float* k, const float* v, float* out,
                          const AttentionShape& s, ThreadPool& pool) {
  if (!attention_tiled_fits(kn, s))
    fail("attention_tiled: causal {} / head_dim {}: needs full attention and a positive head_dim", s.causal,
         s.head_dim);
  if (s.n_q < 0 || s.n_kv <= 0 || s.n_heads <= 0 || s.n_kv_heads <= 0 || s.n_heads % s.n_kv_heads != 0)
    fail("attention_tiled: n_q {}, n_kv {}, n_heads {}, n_kv_heads {}: need n_kv > 0 and heads a multiple of kv heads",
         s.n_q, s.n_kv, s.n_heads, s.n_kv_heads);
  if (s.n_q == 0) return;
  const int64_t hd = s.head_dim, mr = kn.mr, nr = kn.nr;
  // The output columns go nr at a time: a head_dim that is not a multiple of nr (SigLIP's 72) gets its last
  // columns through a zero-padded copy of V's tail, and the running output rows are hd_pad wide.
  const int64_t hd_full = hd / nr * nr, hd_pad = (hd + nr - 1) / nr * nr;
  const int64_t q_stride = s.n_heads * hd, kv_stride = s.n_kv_heads * hd;
  const int64_t group = s.n_heads / s.n_kv_heads;
  const int64_t panels = std::max<int64_t>(1, kQueryRows / mr);
  const int64_t block = panels * mr;
  const int64_t n_blocks = (s.n_q + block - 1) / block;

  // A work item is a head (and a share of its query blocks when there are fewer heads than threads to
  // keep busy): K is packed once per item, every query block of the item reuses it.
  const int64_t chunks = std::min(n_blocks, std::max<int64_t>(1, (2 * pool.size() + s.n_heads - 1) / s.n_heads));
  const int64_t blocks_per_chunk = (n_blocks + chunks - 1) / chunks;
  const int64_t n_tiles = (s.n_kv + kTile - 1) / kTile;

  pool.parallel_for(s.n_heads * chunks, 1, [&](int64_t begin, int64_t end) {
    std::vector<float> qp(static_cast<size_t>(block * hd)), kt(static_cast<size_t>(n_tiles * kTile * hd));
    std::vector<float> sc(static_cast<size_t>(block * kTile)), p(static_cast<size_t>(block * kTile));
    std::vector<float> vt(hd_full < hd ? static_cast<size_t>(kTile * nr) : 0);
    std::vector<float> o(static_cast<size_t>(block * hd_pad)), m(static_cast<size_t>(block)),
        l(static_cast<size_t>(block)), alpha(static_cast<size_t>(block));
    for (int64_t item = begin; item < end; ++item) {
      const int64_t h = item / chunks, chunk = item % chunks;
      const float* kh = k + (h / group) * hd;
      const float* vh = v + (h / group) * hd;
      // K of this head, transposed per tile: tile t, sub-panel u at kt[(t * kTile + u * nr) * hd].
      for (int64_t j0 = 0; j0 < s.n_kv; j0 += kTile) {
        const int64_t nj = std::min(kTile, s.n_kv - j0);
        for (int64_t u = 0; u * nr < nj; ++u)
          kn.pack_b(reinterpret_cast<const std::byte*>(kh + (j0 + u * nr) * kv_stride), kv_stride * sizeof(float),
                    DType::F32, static_cast<int>(std::min(nr, nj - u * nr)), 0, hd, kt.data() + (j0 + u * nr) * hd);
      }
      const int64_t b_end = std::min(n_blocks, (chunk + 1) * blocks_per_chunk);
      for (int64_t qb = chunk * blocks_per_chunk; qb < b_end; ++qb) {
        const int64_t q0 = qb * block;
        const int64_t nq = std::min(block, s.n_q - q0);
        for (int64_t pi = 0; pi < panels; ++pi) {
          const int64_t rows = std::clamp<int64_t>(nq - pi * mr, 0, mr);
          kn.pack_a(q + (q0 + pi * mr) * q_stride + h * hd, q_stride, static_cast<int>(rows), hd,
                    ActRounding::None, qp.data() + pi * hd * mr);
        }
        std::fill(o.begin(), o.end(), 0.0f);
        std::fill(m.begin(), m.end(), -std::numeric_limits<float>::infinity());
        std::fill(l.begin(), l.end(), 0.0f);
        for (int64_t j0 = 0; j0 < s.n_kv; j0 += kTile) {
          const int64_t nj = std::min(kTile, s.n_kv - j0);
          const int64_t n_sub = (nj + nr - 1) / nr;
          for (int64_t sub = 0; sub < n_sub; ++sub)
            for (int64_t pi = 0; pi < panels; ++pi)
              kn.micro(hd, qp.data() + pi * hd * mr, kt.data() + (j0 + sub * nr) * hd, nr,
                       sc.data() + pi * mr * kTile + sub * nr, kTile, false);
          kn.online_softmax(sc.data(), kTile, static_cast<int>(block), nj, kTile, s.scale, m.data(), l.data(),
                            alpha.data(), p.data());
          for (int64_t i = 0; i < block; ++i) {
            float* row = o.data() + i * hd_pad;
            const float a = alpha[static_cast<size_t>(i)];
            for (int64_t d = 0; d < hd_pad; ++d) row[d] *= a;
          }
          for (int64_t pi = 0; pi < panels; ++pi)
            for (int64_t d0 = 0; d0 < hd_full; d0 += nr)
              kn.micro(nj, p.data() + pi * kTile * mr, vh + j0 * kv_stride + d0, kv_stride,
                       o.data() + pi * mr * hd_pad + d0, hd_pad, true);
          if (hd_full < hd) {
            std::fill(vt.begin(), vt.end(), 0.0f);
            for (int64_t j = 0; j < nj; ++j)
              std::copy_n(vh + (j0 + j) * kv_stride + hd_full, hd - hd_full, vt.data() + j * nr);
            for (int64_t pi = 0; pi < panels; ++pi)
              kn.micro(nj, p.data() + pi * kTile * mr, vt.data(), nr, o.data() + pi * mr * hd_pad + hd_full, hd_pad,
                       true);
          }
        }
        for (int64_t i = 0; i < nq; ++i) {
          const float inv = 1.0f / l[static_cast<size_t>(i)];
          const float* row = o.data() + i * hd_pad;
          float* dst = out + (q0 + i) * q_stride + h * hd;
          for (int64_t d = 0; d < hd; ++d) dst[d] = row[d] * inv;
        }
      }
    }
  });
}

}  // namespace kernels
}  // namespace navee
