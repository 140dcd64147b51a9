// DeepSeek-VL2's vision side on tiles (reference: siglip_vit.py VisionTransformer.forward_features with
// ignore_head, modeling_deepseek_vl_v2.py MlpProjector "downsample_mlp_gelu"):
//   x = conv14(tile) + pos_embed            (27 x 27 whole patches of the 384 tile; no CLS, no pre-LN)
//   per block: x += proj(attn(ln1(x))) (full attention, qkv bias);  x += fc2(gelu_tanh(fc1(ln2(x))))
//   features = LN(x)                         (the final norm; the MAP pooling head is not run)
//   per tile: zero-pad to 28 x 28, unfold 2 x 2 (feature c*4 + ki*2 + kj) -> 196 x 4w
//   out = W2 gelu_erf(W0 u + b0) + b2
// The tower is the CLIP trunk (embed_patches, run_blocks: the packed GEMM over all tiles' rows, tiled
// attention per tile) with SigLIP's hyper-parameters (clip_hparams.cpp: no CLS, tanh-GELU).

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/model/clip_model.hpp>

#include "model/clip_ops.hpp"

#include <algorithm>

namespace navee {

using clip_detail::apply_activation;
using clip_detail::apply_linear;
using clip_detail::apply_norm;

void ClipVisionModel::encode_siglip(std::span<const float> pixels, int64_t n_tiles, std::span<float> out,
                                    std::vector<float>* tower_out, ThreadPool& pool) const {
  const ClipHparams& hp = hp_;
  const int64_t e = hp.n_embd, side = hp.patches_per_side(), n_patch = hp.n_patches();
  const int64_t img = hp.image_size, rows = n_tiles * n_patch;
  if (n_tiles < 0) fail("siglip encode: n_tiles {} is negative", n_tiles);
  if (static_cast<int64_t>(pixels.size()) != n_tiles * tile_floats())
    fail("siglip encode: {} pixel values for {} tiles of [3][{}][{}], expected {}", pixels.size(), n_tiles, img, img,
         n_tiles * tile_floats());
  const int64_t n_tok = hp.n_tile_tokens();
  if (static_cast<int64_t>(out.size()) != n_tiles * n_tok * n_out_)
    fail("siglip encode: output holds {} values, expected {} tiles x {} tokens x {}", out.size(), n_tiles, n_tok,
         n_out_);
  if (n_tiles == 0) return;

  std::vector<float> x = embed_patches(pixels, n_tiles, pool);
  run_blocks(x, n_tiles, static_cast<int>(blocks_.size()), nullptr, pool);
  apply_norm(post_ln_, x.data(), rows, e, hp.eps, x.data(), pool);
  if (tower_out != nullptr) *tower_out = x;

  // 2x2 unfold (F.unfold order: channel-major, then kernel row, kernel column), zero past the grid.
  const int64_t ds = hp.dsvl2.downsample, out_side = (side + ds - 1) / ds, in = e * ds * ds;
  std::vector<float> unfolded(static_cast<size_t>(n_tiles * n_tok * in), 0.0f);
  pool.parallel_for(n_tiles * n_tok, clip_detail::kRowGrain, [&](int64_t begin, int64_t end) {
    for (int64_t r = begin; r < end; ++r) {
      const int64_t t = r / n_tok, bi = (r % n_tok) / out_side, bj = (r % n_tok) % out_side;
      float* dst = unfolded.data() + r * in;
      for (int64_t ki = 0; ki < ds; ++ki)
        for (int64_t kj = 0; kj < ds; ++kj) {
          const int64_t pr = bi * ds + ki, pc = bj * ds + kj;
          if (pr >= side || pc >= side) continue;
          const float* src = x.data() + (t * n_patch + pr * side + pc) * e;
          for (int64_t ch = 0; ch < e; ++ch) dst[ch * ds * ds + ki * ds + kj] = src[ch];
        }
    }
  });
  const int64_t n_rows = n_tiles * n_tok, hidden_width = mm_a_.w.rows;
  std::vector<float> hidden(static_cast<size_t>(n_rows * hidden_width));
  apply_linear(mm_a_, unfolded.data(), n_rows, hidden.data(), precision_, pool);
  apply_activation(ClipActivation::Gelu, hidden.data(), n_rows, hidden_width, pool);  // nn.GELU(): exact erf
  apply_linear(mm_b_, hidden.data(), n_rows, out.data(), precision_, pool);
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
