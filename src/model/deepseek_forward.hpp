#pragma once
// The DeepSeekMoE pieces of a block's forward pass, called by DecoderSession::run_block for models with
// LlamaHparams::deepseek set. Everything else (RMSNorms, residual adds, MHA attention, the dense FFN of
// the leading blocks, the head) is the llama code path.

#include <navee/core/thread_pool.hpp>
#include <navee/model/llama_model.hpp>

#include <cstdint>

namespace navee::deepseek {

// Routed experts plus shared experts on normalised rows xn [n][n_embd] -> out [n][n_embd] (overwritten).
// Per token: router scores in f32 (softmax, or sigmoid), greedy top-k (plus the optional selection bias),
// weights optionally renormalised, times expert_weights_scale; tokens are grouped by expert so that each
// chosen expert's matrices are read once per batch and the others not at all.
void moe_ffn(const LlamaModel& model, int layer, const float* xn, int64_t n, float* out, ThreadPool& pool);

// Multi-head latent attention in its absorbed form on normalised rows xn [n][n_embd] at positions
// pos0..pos0+n-1 -> out [n][n_embd] (after attn_output; out may alias xn). cache holds [n_ctx][kv_lora +
// rope] rows: the normalised latent and the roped shared key of every position; rows pos0..pos0+n-1 are
// written here, rounded to f16 values with round_cache (as a llama.cpp cache holds them).
void mla_attention(const LlamaModel& model, int layer, const float* xn, int64_t n, int64_t pos0, float* cache,
                   bool round_cache, float* out, ThreadPool& pool);

}  // namespace navee::deepseek
