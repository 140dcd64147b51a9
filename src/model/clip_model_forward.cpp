// The CLIP ViT forward pass and the LLaVA projector, straight-line like the reference model:
//   x = [CLS; patches . W_patch] + position embedding;  x = pre_LN(x)
//   per block: x += attn(ln1(x)) (full attention, biases);  x += fc2(act(fc1(ln2(x))))
//   features = hidden state after each feature layer, patch rows only (CLS dropped), concatenated
//   out = projector(features)
// Tiles are batched: every matrix product runs over the rows of all tiles at once (so the weights stream
// once per call, not once per tile); attention runs per tile. The products take the packed GEMM (gemm.hpp:
// hundreds of rows, F16 weights) and attention the tiled flash-style kernel (attention_tiled.hpp); both
// hand over to matmul() / attention() where no SIMD GEMM path exists.
#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/kernels/attention_tiled.hpp>
#include <navee/kernels/gemm.hpp>
#include <navee/kernels/ops.hpp>
#include <navee/kernels/ops_vision.hpp>
#include <navee/model/clip_model.hpp>

#include "model/clip_ops.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace navee {

namespace clip_detail {

// y = x . W^T + b over n rows.
void apply_linear(const ClipLinear& l, const float* x, int64_t n, float* y, GemmPrecision precision, ThreadPool& pool) {
  gemm(l.w, x, n, y, l.w.rows, pool, precision);
  if (l.b.n > 0) {
    pool.parallel_for(n, kRowGrain, [&](int64_t begin, int64_t end) {
      add_bias(y + begin * l.w.rows, l.b.data, end - begin, l.w.rows);
    });
  }
}

void apply_norm(const ClipNorm& norm, const float* x, int64_t n, int64_t width, float eps, float* y,
                ThreadPool& pool) {
  pool.parallel_for(n, kRowGrain, [&](int64_t begin, int64_t end) {
    for (int64_t r = begin; r < end; ++r)
      layer_norm(x + r * width, norm.w.data, norm.b.data, width, eps, y + r * width);
  });
}

void apply_activation(ClipActivation act, float* x, int64_t n, int64_t width, ThreadPool& pool) {
  pool.parallel_for(n, kRowGrain, [&](int64_t begin, int64_t end) {
    float* p = x + begin * width;
    const int64_t count = (end - begin) * width;
    switch (act) {
      case ClipActivation::QuickGelu: quick_gelu(p, count, p); break;
      case ClipActivation::Gelu: gelu(p, count, p); break;
      case ClipActivation::Silu: silu(p, count, p); break;
      case ClipActivation::GeluTanh: gelu_tanh(p, count, p); break;
    }
  });
}

}  // namespace clip_detail

using clip_detail::apply_activation;
using clip_detail::apply_linear;
using clip_detail::apply_norm;
using clip_detail::kRowGrain;

std::vector<float> ClipVisionModel::embed_patches(std::span<const float> pixels, int64_t n_tiles, ThreadPool& pool) const {
  const ClipHparams& hp = hp_;
  const int64_t e = hp.n_embd, ps = hp.patch_size, side = hp.patches_per_side(), n_patch = hp.n_patches();
  const int64_t n_pos = hp.n_positions(), img = hp.image_size, patch_len = 3 * ps * ps;
  const int64_t first = hp.class_embd ? 1 : 0;  // the CLS row
  std::vector<float> x(static_cast<size_t>(n_tiles * n_pos * e));
  // Patch embedding as a matrix product: each patch unrolled channel, y, x like ggml's conv kernel; pixels
  // past the last whole patch are not read (SigLIP-384/14).
  std::vector<float> patches(static_cast<size_t>(n_patch * patch_len));
  for (int64_t t = 0; t < n_tiles; ++t) {
    const float* tile = pixels.data() + t * tile_floats();
    pool.parallel_for(n_patch, kRowGrain, [&](int64_t begin, int64_t end) {
      for (int64_t p = begin; p < end; ++p) {
        const int64_t y0 = (p / side) * ps;
        const int64_t x0 = (p % side) * ps;
        float* dst = patches.data() + p * patch_len;
        for (int64_t c = 0; c < 3; ++c)
          for (int64_t ky = 0; ky < ps; ++ky, dst += ps)
            std::memcpy(dst, tile + (c * img + y0 + ky) * img + x0, static_cast<size_t>(ps) * sizeof(float));
      }
    });
    float* rows = x.data() + (t * n_pos + first) * e;
    gemm(patch_embd_, patches.data(), n_patch, rows, e, pool, precision_);
    if (patch_bias_.n > 0) add_bias(rows, patch_bias_.data, n_patch, e);
  }
  // CLS first, at position 0 (the reference model's order), then position embeddings on every row.
  std::vector<float> pos_row(static_cast<size_t>(e));
  for (int64_t i = 0; i < n_pos; ++i) {
    weight_row(position_embd_, i, pos_row.data());
    for (int64_t t = 0; t < n_tiles; ++t) {
      float* row = x.data() + (t * n_pos + i) * e;
      if (i < first) std::copy_n(class_embd_.data, e, row);
      add(row, pos_row.data(), e, row);
    }
  }
  if (pre_ln_.w.n > 0) apply_norm(pre_ln_, x.data(), n_tiles * n_pos, e, hp.eps, x.data(), pool);
  return x;
}

void ClipVisionModel::run_blocks(std::vector<float>& x, int64_t n_tiles, int n_blocks,
                                 const std::function<void(int)>& after_block, ThreadPool& pool) const {
  const ClipHparams& hp = hp_;
  const int64_t e = hp.n_embd, n_pos = hp.n_positions(), n_rows = n_tiles * n_pos;
  std::vector<float> h(static_cast<size_t>(n_rows * e));
  std::vector<float> q(h.size()), k(h.size()), v(h.size()), attn(h.size());
  std::vector<float> ff(static_cast<size_t>(n_rows * hp.n_ff));
  AttentionShape shape;
  shape.n_q = n_pos;
  shape.pos0 = 0;
  shape.n_kv = n_pos;
  shape.n_heads = hp.n_head;
  shape.n_kv_heads = hp.n_head;
  shape.head_dim = hp.head_dim;
  shape.scale = 1.0f / std::sqrt(static_cast<float>(hp.head_dim));
  shape.causal = false;
  for (int l = 0; l < n_blocks; ++l) {
    const ClipBlock& b = blocks_[static_cast<size_t>(l)];
    apply_norm(b.ln1, x.data(), n_rows, e, hp.eps, h.data(), pool);
    apply_linear(b.q, h.data(), n_rows, q.data(), precision_, pool);
    apply_linear(b.k, h.data(), n_rows, k.data(), precision_, pool);
    apply_linear(b.v, h.data(), n_rows, v.data(), precision_, pool);
    for (int64_t t = 0; t < n_tiles; ++t) {
      const int64_t off = t * n_pos * e;
      attention_tiled(q.data() + off, k.data() + off, v.data() + off, attn.data() + off, shape, pool);
    }
    apply_linear(b.out, attn.data(), n_rows, h.data(), precision_, pool);
    add(x.data(), h.data(), n_rows * e, x.data());

    apply_norm(b.ln2, x.data(), n_rows, e, hp.eps, h.data(), pool);
    apply_linear(b.fc1, h.data(), n_rows, ff.data(), precision_, pool);
    apply_activation(hp.activation, ff.data(), n_rows, hp.n_ff, pool);
    apply_linear(b.fc2, ff.data(), n_rows, h.data(), precision_, pool);
    add(x.data(), h.data(), n_rows * e, x.data());
    if (after_block) after_block(l + 1);
  }
}

std::vector<float> ClipVisionModel::encode(std::span<const float> pixels, int64_t n_tiles, ThreadPool& pool) const {
  if (n_tiles < 0) fail("clip encode: n_tiles {} is negative", n_tiles);
  std::vector<float> out(static_cast<size_t>(n_tiles * n_image_tokens() * n_out_));
  encode(pixels, n_tiles, out, pool);
  return out;
}

void ClipVisionModel::encode(std::span<const float> pixels, int64_t n_tiles, std::span<float> out,
                             ThreadPool& pool) const {
  if (hp_.projector == ClipProjector::DeepseekVl2) return encode_siglip(pixels, n_tiles, out, nullptr, pool);
  const ClipHparams& hp = hp_;
  const int64_t e = hp.n_embd;
  const int64_t n_patch = hp.n_patches();
  const int64_t n_pos = hp.n_positions();
  const int64_t img = hp.image_size;
  if (n_tiles < 0) fail("clip encode: n_tiles {} is negative", n_tiles);
  if (static_cast<int64_t>(pixels.size()) != n_tiles * tile_floats())
    fail("clip encode: {} pixel values for {} tiles of [3][{}][{}], expected {}", pixels.size(), n_tiles, img, img,
         n_tiles * tile_floats());
  if (static_cast<int64_t>(out.size()) != n_tiles * n_patch * n_out_)
    fail("clip encode: output holds {} values, expected {} tiles x {} tokens x {}", out.size(), n_tiles, n_patch,
         n_out_);
  if (n_tiles == 0) return;
  std::vector<float> x = embed_patches(pixels, n_tiles, pool);

  // Features: patch rows of each feature layer side by side.
  const int64_t n_fl = static_cast<int64_t>(hp.feature_layers.size());
  const int64_t feat_width = e * n_fl;
  std::vector<float> feats(static_cast<size_t>(n_tiles * n_patch * feat_width));
  auto collect = [&](int layer) {
    for (int64_t j = 0; j < n_fl; ++j) {
      if (hp.feature_layers[static_cast<size_t>(j)] != layer) continue;
      // post-LN belongs to the last stored block's output; earlier hidden states are taken raw.
      const bool post = layer == hp.n_layer && post_ln_.w.n > 0;
      pool.parallel_for(n_tiles * n_patch, kRowGrain, [&](int64_t begin, int64_t end) {
        for (int64_t r = begin; r < end; ++r) {
          const int64_t t = r / n_patch;
          const float* src = x.data() + (t * n_pos + 1 + r % n_patch) * e;
          float* dst = feats.data() + r * feat_width + j * e;
          if (post) layer_norm(src, post_ln_.w.data, post_ln_.b.data, e, hp.eps, dst);
          else std::copy_n(src, e, dst);
        }
      });
    }
  };
  collect(0);

  run_blocks(x, n_tiles, hp.blocks_to_run(), collect, pool);

  // Projector (the reference model's GELU is exact: erf).
  const int64_t n_feat_rows = n_tiles * n_patch;
  std::vector<float> hidden(static_cast<size_t>(n_feat_rows * mm_a_.w.rows));
  apply_linear(mm_a_, feats.data(), n_feat_rows, hidden.data(), precision_, pool);
  if (hp.projector == ClipProjector::MlpNorm)
    apply_norm(mm_norm_a_, hidden.data(), n_feat_rows, mm_a_.w.rows, hp.eps, hidden.data(), pool);
  apply_activation(ClipActivation::Gelu, hidden.data(), n_feat_rows, mm_a_.w.rows, pool);
  apply_linear(mm_b_, hidden.data(), n_feat_rows, out.data(), precision_, pool);
  if (hp.projector == ClipProjector::MlpNorm)
    apply_norm(mm_norm_b_, out.data(), n_feat_rows, n_out_, hp.eps, out.data(), pool);
}

}  // namespace navee
