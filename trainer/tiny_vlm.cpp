#include "tiny_vlm.hpp"

#include <cmath>
#include <stdexcept>

namespace navee::trainer {

namespace {

using torch::indexing::Slice;

torch::nn::Linear linear(int64_t in, int64_t out, bool bias) {
  return torch::nn::Linear(torch::nn::LinearOptions(in, out).bias(bias));
}

torch::Tensor rms_norm(const torch::Tensor& x, const torch::Tensor& w, double eps) {
  return x * torch::rsqrt(x.pow(2).mean(-1, /*keepdim=*/true) + eps) * w;
}

torch::Tensor quick_gelu(const torch::Tensor& x) { return x * torch::sigmoid(1.702 * x); }

// [B, T, H * D] -> [B, H, T, D]
torch::Tensor split_heads(const torch::Tensor& x, int64_t heads) {
  const auto b = x.size(0), t = x.size(1);
  return x.view({b, t, heads, x.size(2) / heads}).transpose(1, 2);
}
torch::Tensor merge_heads(const torch::Tensor& x) {
  const auto b = x.size(0), t = x.size(2);
  return x.transpose(1, 2).contiguous().view({b, t, -1});
}

// Rotation of adjacent pairs (2i, 2i + 1) by theta_i: GGUF's llama layout. x [B, H, T, D].
torch::Tensor rope_adjacent(const torch::Tensor& x, const torch::Tensor& cos, const torch::Tensor& sin) {
  const auto sizes = x.sizes().vec();
  auto pairs = x.view({sizes[0], sizes[1], sizes[2], sizes[3] / 2, 2});
  auto x0 = pairs.select(-1, 0), x1 = pairs.select(-1, 1);
  auto r0 = x0 * cos - x1 * sin;
  auto r1 = x0 * sin + x1 * cos;
  return torch::stack({r0, r1}, -1).view(sizes);
}

// Queries at the last q.size(-2) of k.size(-2) positions; causal: each sees the keys up to its own.
torch::Tensor attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v, bool causal) {
  const double scale = 1.0 / std::sqrt(static_cast<double>(q.size(-1)));
  auto scores = torch::matmul(q, k.transpose(-2, -1)) * scale;
  if (causal) {
    const auto t = q.size(-2), n = k.size(-2);
    auto mask = torch::ones({t, n}, torch::kBool).triu(n - t + 1);
    scores = scores.masked_fill(mask, -std::numeric_limits<float>::infinity());
  }
  return torch::matmul(torch::softmax(scores, -1), v);
}

}  // namespace

VisionBlockImpl::VisionBlockImpl(const TinyVlmShape& s) : heads(s.v_heads) {
  const auto e = s.v_embd;
  ln1 = register_module("ln1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({e}).eps(s.v_eps)));
  ln2 = register_module("ln2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({e}).eps(s.v_eps)));
  q = register_module("q", linear(e, e, true));
  k = register_module("k", linear(e, e, true));
  v = register_module("v", linear(e, e, true));
  out = register_module("out", linear(e, e, true));
  fc1 = register_module("fc1", linear(e, s.v_ff, true));
  fc2 = register_module("fc2", linear(s.v_ff, e, true));
}

torch::Tensor VisionBlockImpl::forward(const torch::Tensor& x) {
  auto n = ln1(x);
  auto a = attention(split_heads(q(n), heads), split_heads(k(n), heads), split_heads(v(n), heads), false);
  auto h = x + out(merge_heads(a));
  return h + fc2(quick_gelu(fc1(ln2(h))));
}

DecoderBlockImpl::DecoderBlockImpl(const TinyVlmShape& s) : heads(s.t_heads), eps(s.rms_eps) {
  const auto e = s.t_embd;
  attn_norm = register_parameter("attn_norm", torch::ones({e}));
  ffn_norm = register_parameter("ffn_norm", torch::ones({e}));
  q = register_module("q", linear(e, e, false));
  k = register_module("k", linear(e, e, false));
  v = register_module("v", linear(e, e, false));
  o = register_module("o", linear(e, e, false));
  gate = register_module("gate", linear(e, s.t_ff, false));
  up = register_module("up", linear(e, s.t_ff, false));
  down = register_module("down", linear(s.t_ff, e, false));
}

torch::Tensor DecoderBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& cos, const torch::Tensor& sin,
                                        const torch::Tensor& past_k, const torch::Tensor& past_v, torch::Tensor* k_out,
                                        torch::Tensor* v_out) {
  auto n = rms_norm(x, attn_norm, eps);
  auto qh = rope_adjacent(split_heads(q(n), heads), cos, sin);
  auto kh = rope_adjacent(split_heads(k(n), heads), cos, sin);
  auto vh = split_heads(v(n), heads);
  if (k_out != nullptr) *k_out = kh;
  if (v_out != nullptr) *v_out = vh;
  if (past_k.defined()) {
    const auto b = x.size(0);
    kh = torch::cat({past_k.expand({b, -1, -1, -1}), kh}, 2);
    vh = torch::cat({past_v.expand({b, -1, -1, -1}), vh}, 2);
  }
  auto h = x + o(merge_heads(attention(qh, kh, vh, true)));
  auto m = rms_norm(h, ffn_norm, eps);
  return h + down(torch::silu(gate(m)) * up(m));
}

TinyVlmImpl::TinyVlmImpl(const TinyVlmShape& s) : shape(s) {
  if (s.n_vocab <= 0) throw std::invalid_argument("TinyVlm: n_vocab must be positive");
  const auto e = s.v_embd;
  const auto patch_len = 3 * s.patch_size * s.patch_size;
  // CLIP-like initialisation scales: small embeddings, unit-variance linear layers (torch's defaults).
  patch_embd = register_parameter("patch_embd", torch::randn({e, patch_len}) / std::sqrt(double(patch_len)));
  class_embd = register_parameter("class_embd", torch::randn({e}) * 0.02);
  position_embd = register_parameter("position_embd", torch::randn({s.n_patches() + 1, e}) * 0.02);
  pre_ln = register_module("pre_ln", torch::nn::LayerNorm(torch::nn::LayerNormOptions({e}).eps(s.v_eps)));
  v_blocks = register_module("v_blocks", torch::nn::ModuleList());
  for (int64_t i = 0; i < s.v_layers; ++i) v_blocks->push_back(VisionBlock(s));
  mm0 = register_module("mm0", linear(e, s.t_embd, true));
  mm2 = register_module("mm2", linear(s.t_embd, s.t_embd, true));

  token_embd = register_module("token_embd", torch::nn::Embedding(s.n_vocab, s.t_embd));
  torch::nn::init::normal_(token_embd->weight, 0.0, 0.02);
  t_blocks = register_module("t_blocks", torch::nn::ModuleList());
  for (int64_t i = 0; i < s.t_layers; ++i) t_blocks->push_back(DecoderBlock(s));
  output_norm = register_parameter("output_norm", torch::ones({s.t_embd}));
  output = register_module("output", linear(s.t_embd, s.n_vocab, false));

  const int64_t head_dim = s.t_embd / s.t_heads, max_pos = 512;
  auto i = torch::arange(head_dim / 2, torch::kFloat64);
  auto inv_freq = torch::pow(s.rope_base, -2.0 * i / static_cast<double>(head_dim));
  auto angles = torch::outer(torch::arange(max_pos, torch::kFloat64), inv_freq);
  rope_cos = register_buffer("rope_cos", torch::cos(angles).to(torch::kFloat32));
  rope_sin = register_buffer("rope_sin", torch::sin(angles).to(torch::kFloat32));
}

torch::Tensor TinyVlmImpl::image_rows(const torch::Tensor& pixels) {
  const auto b = pixels.size(0), p = shape.patch_size, side = shape.image_size / shape.patch_size;
  // [B, 3, side, p, side, p] -> [B, side(y), side(x), 3, p(y), p(x)]: patch p = y * side + x, unrolled
  // channel, y, x as navee's (and ggml's) patch convolution reads it.
  auto patches = pixels.view({b, 3, side, p, side, p}).permute({0, 2, 4, 1, 3, 5}).reshape({b, side * side, 3 * p * p});
  auto x = torch::matmul(patches, patch_embd.t());
  x = torch::cat({class_embd.view({1, 1, -1}).expand({b, 1, shape.v_embd}), x}, 1) + position_embd;
  x = pre_ln(x);
  for (const auto& m : *v_blocks) x = m->as<VisionBlock>()->forward(x);
  auto features = x.index({Slice(), Slice(1, torch::indexing::None)});
  return mm2(torch::gelu(mm0(features)));
}

torch::Tensor TinyVlmImpl::hidden(const torch::Tensor& prefix, const torch::Tensor& rows, const torch::Tensor& suffix,
                                  int64_t n_blocks) {
  const int64_t p = prefix.size(1), t = p + rows.size(1) + suffix.size(1);
  if (t > rope_cos.size(0)) throw std::invalid_argument("TinyVlm: sequence longer than the RoPE table");
  const int64_t last = n_blocks < 0 ? shape.t_layers : n_blocks;
  const bool shared = prefix.size(0) > 1 && p > 0 && torch::equal(prefix, prefix[0].unsqueeze(0).expand_as(prefix));
  if (!shared) {
    auto x = torch::cat({token_embd(prefix), rows, token_embd(suffix)}, 1);
    auto cos = rope_cos.index({Slice(0, t)}), sin = rope_sin.index({Slice(0, t)});
    for (int64_t i = 0; i < last; ++i)
      x = t_blocks[static_cast<size_t>(i)]->as<DecoderBlock>()->forward(x, cos, sin, {}, {}, nullptr, nullptr);
    return x;
  }
  auto head = token_embd(prefix.index({Slice(0, 1)}));
  auto x = torch::cat({rows, token_embd(suffix)}, 1);
  auto cos_p = rope_cos.index({Slice(0, p)}), sin_p = rope_sin.index({Slice(0, p)});
  auto cos_r = rope_cos.index({Slice(p, t)}), sin_r = rope_sin.index({Slice(p, t)});
  for (int64_t i = 0; i < last; ++i) {
    auto* block = t_blocks[static_cast<size_t>(i)]->as<DecoderBlock>();
    torch::Tensor k, v;
    head = block->forward(head, cos_p, sin_p, {}, {}, &k, &v);
    x = block->forward(x, cos_r, sin_r, k, v, nullptr, nullptr);
  }
  return torch::cat({head.expand({x.size(0), -1, -1}), x}, 1);
}

torch::Tensor TinyVlmImpl::logits(const torch::Tensor& hidden_states) {
  return output(rms_norm(hidden_states, output_norm, shape.rms_eps));
}

std::map<std::string, torch::Tensor> TinyVlmImpl::gguf_tensors() {
  std::map<std::string, torch::Tensor> t;
  auto put = [&](const std::string& name, const torch::Tensor& v) { t[name] = v.detach().contiguous(); };
  // Text model (llama.cpp's llama names).
  put("token_embd.weight", token_embd->weight);
  put("output_norm.weight", output_norm);
  put("output.weight", output->weight);
  for (int64_t i = 0; i < shape.t_layers; ++i) {
    auto* b = t_blocks[static_cast<size_t>(i)]->as<DecoderBlock>();
    const std::string p = "blk." + std::to_string(i) + ".";
    put(p + "attn_norm.weight", b->attn_norm);
    put(p + "attn_q.weight", b->q->weight);
    put(p + "attn_k.weight", b->k->weight);
    put(p + "attn_v.weight", b->v->weight);
    put(p + "attn_output.weight", b->o->weight);
    put(p + "ffn_norm.weight", b->ffn_norm);
    put(p + "ffn_gate.weight", b->gate->weight);
    put(p + "ffn_up.weight", b->up->weight);
    put(p + "ffn_down.weight", b->down->weight);
  }
  // mmproj (the legacy LLaVA converter's names, as downloaded LLaVA-1.5 mmproj files have them).
  put("v.patch_embd.weight", patch_embd);
  put("v.class_embd", class_embd);
  put("v.position_embd.weight", position_embd);
  put("v.pre_ln.weight", pre_ln->weight);
  put("v.pre_ln.bias", pre_ln->bias);
  for (int64_t i = 0; i < shape.v_layers; ++i) {
    auto* b = v_blocks[static_cast<size_t>(i)]->as<VisionBlock>();
    const std::string p = "v.blk." + std::to_string(i) + ".";
    const std::pair<const char*, torch::nn::Linear*> linears[] = {
        {"attn_q", &b->q}, {"attn_k", &b->k}, {"attn_v", &b->v}, {"attn_out", &b->out},
        // The legacy converter's swapped names: fc1 (E -> n_ff) as ffn_down, fc2 as ffn_up.
        {"ffn_down", &b->fc1}, {"ffn_up", &b->fc2}};
    for (const auto& [name, l] : linears) {
      put(p + name + ".weight", (*l)->weight);
      put(p + name + ".bias", (*l)->bias);
    }
    put(p + "ln1.weight", b->ln1->weight);
    put(p + "ln1.bias", b->ln1->bias);
    put(p + "ln2.weight", b->ln2->weight);
    put(p + "ln2.bias", b->ln2->bias);
  }
  put("mm.0.weight", mm0->weight);
  put("mm.0.bias", mm0->bias);
  put("mm.2.weight", mm2->weight);
  put("mm.2.bias", mm2->bias);
  return t;
}

}  // namespace navee::trainer
