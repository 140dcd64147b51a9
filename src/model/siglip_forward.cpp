// DeepSeek-VL2's vision side on tiles (reference: siglip_vit.py VisionTransformer.forward_features with
// ignore_head, modeling_deepseek_vl_v2.py MlpProjector "downsample_mlp_gelu"):
//   x = conv14(tile) + pos_embed            (27 x 27 whole patches of the 384 tile; no CLS, no pre-LN)
//   per block: x += proj(attn(ln1(x))) (full attention, qkv bias);  x += fc2(gelu_tanh(fc1(ln2(x))))
//   features = LN(x)                         (the final norm; the MAP pooling head is not run)
//   per tile: zero-pad to 28 x 28, unfold 2 x 2 (feature c*4 + ki*2 + kj) -> 196 x 4w
//   out = W2 gelu_erf(W0 u + b0) + b2
// Every product runs over all tiles' rows at once; attention per tile.

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/kernels/matmul.hpp>
#include <navee/kernels/ops.hpp>
#include <navee/kernels/ops_vision.hpp>
#include <navee/model/clip_model.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace navee {

namespace {

constexpr int64_t kGrain = 16;

void linear(const ClipLinear& l, const float* x, int64_t n, float* y, ThreadPool& pool) {
  matmul(l.w, x, n, y, l.w.rows, pool);
  if (l.b.n > 0)
    pool.parallel_for(n, kGrain, [&](int64_t b, int64_t e) { add_bias(y + b * l.w.rows, l.b.data, e - b, l.w.rows); });
}

void norm(const ClipNorm& nm, const float* x, int64_t n, int64_t width, float eps, float* y, ThreadPool& pool) {
  pool.parallel_for(n, kGrain, [&](int64_t b, int64_t e) {
    for (int64_t r = b; r < e; ++r) layer_norm(x + r * width, nm.w.data, nm.b.data, width, eps, y + r * width);
  });
}

}  // namespace

void ClipVisionModel::encode_siglip(std::span<const float> pixels, int64_t n_tiles, std::span<float> out,
                                    std::vector<float>* tower_out, ThreadPool& pool) const {
    const ClipVisionModel& m = *this;
    const ClipHparams& hp = m.hp_;
    const int64_t e = hp.n_embd, ps = hp.patch_size, side = hp.patches_per_side(), n_patch = hp.n_patches();
    const int64_t img = hp.image_size, patch_len = 3 * ps * ps, rows = n_tiles * n_patch;
    if (static_cast<int64_t>(pixels.size()) != n_tiles * m.tile_floats())
      fail("siglip encode: {} pixel values for {} tiles of [3][{}][{}], expected {}", pixels.size(), n_tiles, img,
           img, n_tiles * m.tile_floats());
    const int64_t n_tok = hp.n_tile_tokens();
    if (static_cast<int64_t>(out.size()) != n_tiles * n_tok * m.n_out_)
      fail("siglip encode: output holds {} values, expected {} tiles x {} tokens x {}", out.size(), n_tiles, n_tok,
           m.n_out_);
    if (n_tiles == 0) return;

    // Patch embedding: each patch unrolled channel, y, x (the conv kernel's order); pixels past the last
    // whole patch are not read.
    std::vector<float> x(static_cast<size_t>(rows * e));
    std::vector<float> patches(static_cast<size_t>(n_patch * patch_len));
    std::vector<float> pos(static_cast<size_t>(e));
    for (int64_t t = 0; t < n_tiles; ++t) {
      const float* tile = pixels.data() + t * m.tile_floats();
      for (int64_t p = 0; p < n_patch; ++p) {
        const int64_t y0 = (p / side) * ps, x0 = (p % side) * ps;
        float* dst = patches.data() + p * patch_len;
        for (int64_t c = 0; c < 3; ++c)
          for (int64_t ky = 0; ky < ps; ++ky, dst += ps)
            std::memcpy(dst, tile + (c * img + y0 + ky) * img + x0, static_cast<size_t>(ps) * sizeof(float));
      }
      float* dst = x.data() + t * n_patch * e;
      matmul(m.patch_embd_, patches.data(), n_patch, dst, e, pool);
      if (m.patch_bias_.n > 0) add_bias(dst, m.patch_bias_.data, n_patch, e);
    }
    for (int64_t p = 0; p < n_patch; ++p) {
      weight_row(m.position_embd_, p, pos.data());
      for (int64_t t = 0; t < n_tiles; ++t) add(x.data() + (t * n_patch + p) * e, pos.data(), e, x.data() + (t * n_patch + p) * e);
    }

    std::vector<float> h(x.size()), q(x.size()), k(x.size()), v(x.size()), attn(x.size());
    std::vector<float> ff(static_cast<size_t>(rows * hp.n_ff));
    AttentionShape shape;
    shape.n_q = shape.n_kv = n_patch;
    shape.n_heads = shape.n_kv_heads = hp.n_head;
    shape.head_dim = hp.head_dim;
    shape.scale = 1.0f / std::sqrt(static_cast<float>(hp.head_dim));
    shape.causal = false;
    for (const ClipBlock& b : m.blocks_) {
      norm(b.ln1, x.data(), rows, e, hp.eps, h.data(), pool);
      linear(b.q, h.data(), rows, q.data(), pool);
      linear(b.k, h.data(), rows, k.data(), pool);
      linear(b.v, h.data(), rows, v.data(), pool);
      for (int64_t t = 0; t < n_tiles; ++t) {
        const int64_t off = t * n_patch * e;
        attention(q.data() + off, k.data() + off, v.data() + off, attn.data() + off, shape, pool);
      }
      linear(b.out, attn.data(), rows, h.data(), pool);
      add(x.data(), h.data(), rows * e, x.data());
      norm(b.ln2, x.data(), rows, e, hp.eps, h.data(), pool);
      linear(b.fc1, h.data(), rows, ff.data(), pool);
      pool.parallel_for(rows, kGrain, [&](int64_t b0, int64_t b1) {
        gelu_tanh(ff.data() + b0 * hp.n_ff, (b1 - b0) * hp.n_ff, ff.data() + b0 * hp.n_ff);
      });
      linear(b.fc2, ff.data(), rows, h.data(), pool);
      add(x.data(), h.data(), rows * e, x.data());
    }
    norm(m.post_ln_, x.data(), rows, e, hp.eps, x.data(), pool);
    if (tower_out != nullptr) *tower_out = x;

    // 2x2 unfold (F.unfold order: channel-major, then kernel row, kernel column), zero past the grid.
    const int64_t ds = hp.dsvl2.downsample, out_side = (side + ds - 1) / ds, in = e * ds * ds;
    std::vector<float> unfolded(static_cast<size_t>(n_tiles * n_tok * in), 0.0f);
    for (int64_t t = 0; t < n_tiles; ++t)
      for (int64_t bi = 0; bi < out_side; ++bi)
        for (int64_t bj = 0; bj < out_side; ++bj) {
          float* dst = unfolded.data() + ((t * n_tok) + bi * out_side + bj) * in;
          for (int64_t ki = 0; ki < ds; ++ki)
            for (int64_t kj = 0; kj < ds; ++kj) {
              const int64_t r = bi * ds + ki, c = bj * ds + kj;
              if (r >= side || c >= side) continue;
              const float* src = x.data() + (t * n_patch + r * side + c) * e;
              for (int64_t ch = 0; ch < e; ++ch) dst[ch * ds * ds + ki * ds + kj] = src[ch];
            }
        }
    const int64_t n_rows = n_tiles * n_tok;
    std::vector<float> hidden(static_cast<size_t>(n_rows * m.mm_a_.w.rows));
    linear(m.mm_a_, unfolded.data(), n_rows, hidden.data(), pool);
    pool.parallel_for(n_rows, kGrain, [&](int64_t b0, int64_t b1) {
      const int64_t w = m.mm_a_.w.rows;
      gelu(hidden.data() + b0 * w, (b1 - b0) * w, hidden.data() + b0 * w);
    });
    linear(m.mm_b_, hidden.data(), n_rows, out.data(), pool);
}

std::vector<float> ClipVisionModel::tower_features(std::span<const float> pixels, int64_t n_tiles,
                                                   ThreadPool& pool) const {
  if (hp_.projector != ClipProjector::DeepseekVl2)
    fail("{}: tower_features is for deepseek-vl2 mmproj files (this one is a LLaVA projector)", file_->display_name());
  std::vector<float> out(static_cast<size_t>(n_tiles * n_image_tokens() * n_out_));
  std::vector<float> tower;
  encode_siglip(pixels, n_tiles, out, &tower, pool);
  return tower;
}

}  // namespace navee
