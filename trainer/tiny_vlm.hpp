#pragma once
// The trained embedded VLM in libtorch: LLaVA-1.5's architecture at a small size (CLIP-style ViT, the
// two-layer MLP projector, a llama decoder), written so that every operation is the one navee runs on the
// exported GGUF files (src/model/clip_model_forward.cpp, decoder_session.cpp): patch rows unrolled as
// (channel, y, x), the class token first, pre-LN, quick-GELU in the tower, erf-GELU in the projector,
// RMSNorm, RoPE on adjacent pairs (GGUF's llama layout, so no permutation at export), SwiGLU.
// A second, independent implementation of the model: the agreement test compares the two.

#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <string>

namespace navee::trainer {

struct TinyVlmShape {
  // Sized so that it trains on two CPU cores in under an hour (docs/model.md) and still has LLaVA's
  // structure. Vision: a 112x112 tile of 16x16 patches, 49 image rows.
  int64_t image_size = 112;
  int64_t patch_size = 16;
  int64_t v_embd = 128;
  int64_t v_ff = 512;
  int64_t v_layers = 4;
  int64_t v_heads = 2;
  double v_eps = 1e-5;
  // Language model (llama): 8 blocks, the fewest the issue allows, so that exits have room to differ.
  int64_t n_vocab = 0;  // the demo vocabulary's size
  int64_t t_embd = 192;
  int64_t t_ff = 512;
  int64_t t_layers = 8;
  int64_t t_heads = 3;
  double rms_eps = 1e-5;
  double rope_base = 10000.0;

  int64_t n_patches() const { return (image_size / patch_size) * (image_size / patch_size); }
};

struct VisionBlockImpl : torch::nn::Module {
  VisionBlockImpl(const TinyVlmShape& s);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::LayerNorm ln1{nullptr}, ln2{nullptr};
  torch::nn::Linear q{nullptr}, k{nullptr}, v{nullptr}, out{nullptr}, fc1{nullptr}, fc2{nullptr};
  int64_t heads;
};
TORCH_MODULE(VisionBlock);

struct DecoderBlockImpl : torch::nn::Module {
  DecoderBlockImpl(const TinyVlmShape& s);
  // x [B, T, E] at positions past .. past + T - 1 (cos/sin [T, head_dim / 2] for them), attending to the
  // keys and values of `past` earlier positions given in past_k / past_v ([1 or B, H, past, D]; undefined
  // for none) and to its own causally. The block's own keys and values are returned in k_out / v_out.
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& cos, const torch::Tensor& sin,
                        const torch::Tensor& past_k, const torch::Tensor& past_v, torch::Tensor* k_out,
                        torch::Tensor* v_out);
  torch::Tensor attn_norm, ffn_norm;
  torch::nn::Linear q{nullptr}, k{nullptr}, v{nullptr}, o{nullptr}, gate{nullptr}, up{nullptr}, down{nullptr};
  int64_t heads;
  double eps;
};
TORCH_MODULE(DecoderBlock);

struct TinyVlmImpl : torch::nn::Module {
  explicit TinyVlmImpl(const TinyVlmShape& s);

  // pixels [B, 3, S, S] normalised as navee's preprocessing does -> image rows [B, n_patches, t_embd].
  torch::Tensor image_rows(const torch::Tensor& pixels);
  // The decoder over [prefix tokens][image rows][suffix tokens] for a batch whose prompts share one
  // layout (same prefix and suffix lengths): prefix [B, P], suffix [B, S] token ids. Returns the hidden
  // states after `n_blocks` blocks (all when < 0), before the final norm: [B, P + n_patches + S, t_embd].
  // A prefix whose rows are all equal (the system text every prompt starts with) runs once, for one row,
  // and its keys and values serve the whole batch: the same numbers, a third less work in training.
  torch::Tensor hidden(const torch::Tensor& prefix, const torch::Tensor& rows, const torch::Tensor& suffix,
                       int64_t n_blocks = -1);
  // Final norm + output head.
  torch::Tensor logits(const torch::Tensor& hidden_states);

  // Every parameter under its GGUF name (the text model's and the mmproj's names, as navee reads them),
  // with the GGUF row-major shape of its data (torch's [out, in] is GGUF's ne {in, out}).
  std::map<std::string, torch::Tensor> gguf_tensors();

  TinyVlmShape shape;
  // Vision tower.
  torch::Tensor patch_embd, class_embd, position_embd;
  torch::nn::LayerNorm pre_ln{nullptr};
  torch::nn::ModuleList v_blocks;
  torch::nn::Linear mm0{nullptr}, mm2{nullptr};
  // Decoder.
  torch::nn::Embedding token_embd{nullptr};
  torch::nn::ModuleList t_blocks;
  torch::Tensor output_norm;
  torch::nn::Linear output{nullptr};
  torch::Tensor rope_cos, rope_sin;  // [max positions, head_dim / 2], buffers
};
TORCH_MODULE(TinyVlm);

}  // namespace navee::trainer
