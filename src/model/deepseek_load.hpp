#pragma once
// Loading the DeepSeekMoE parts of a decoder (llama_hparams.cpp and llama_model.cpp call these when
// general.architecture is `deepseek` or `deepseek2`).

#include <navee/model/llama_model.hpp>

namespace navee::gguf {
class Reader;
}

namespace navee {

// deepseek2: the latent-attention geometry (kv_lora, nope/rope split, value head, softmax scale) into
// hp.deepseek, hp.head_dim (the query/key head) and hp.rope (the rope slice).
void read_deepseek2_attention(const gguf::Reader& f, LlamaHparams& hp);
// Both: the expert counts, widths and router settings into hp.deepseek.
void read_deepseek_moe(const gguf::Reader& f, LlamaHparams& hp);

// Block `layer`'s latent-attention and expert weights (attn_norm, ffn_norm, attn_q/k/v/output and the
// dense FFN stay in the LlamaBlock).
DeepseekBlock load_deepseek_block(const gguf::Reader& f, const LlamaHparams& hp, int layer, LlamaBlock& base);

}  // namespace navee
