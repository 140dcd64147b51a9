#pragma once
// A DeepSeek-VL2 fixture folder (../shared/fixtures/models/deepseek-vl2/NAME: config.json + BF16
// model.safetensors) as a text GGUF laid out as docs/deepseek-vl2.md ("GGUF layout") says `navee convert`
// writes it: llama.cpp's `deepseek` (MHA, q/k rows permuted for adjacent-pair rope) or `deepseek2` (MLA,
// kv_b_proj split into attn_k_b / attn_v_b) names, shapes and keys. A test helper only, so that the decoder
// is checked against the golden data independently of the converter; no tokenizer keys are written.

#include <navee/core/dtype.hpp>
#include <navee/core/quant.hpp>
#include <navee/gguf/writer.hpp>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

namespace navee::test {

// The tensors of one safetensors file, widened to f32 (BF16, F16 or F32 sources).
class SafetensorsF32 {
 public:
  struct Tensor {
    std::vector<int64_t> shape;  // as stored (row-major, outermost first)
    std::vector<float> values;
  };

  explicit SafetensorsF32(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      ADD_FAILURE() << "cannot open " << path;
      return;
    }
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    uint64_t header_len = 0;
    std::memcpy(&header_len, bytes.data(), sizeof header_len);
    const auto header = nlohmann::json::parse(bytes.begin() + 8, bytes.begin() + 8 + static_cast<int64_t>(header_len));
    const char* base = bytes.data() + 8 + header_len;
    for (const auto& [name, info] : header.items()) {
      if (name == "__metadata__") continue;
      Tensor t;
      t.shape = info.at("shape").get<std::vector<int64_t>>();
      const auto offsets = info.at("data_offsets").get<std::vector<size_t>>();
      const std::string dtype = info.at("dtype").get<std::string>();
      const char* src = base + offsets[0];
      const size_t nbytes = offsets[1] - offsets[0];
      if (dtype == "F32") {
        t.values.resize(nbytes / 4);
        std::memcpy(t.values.data(), src, nbytes);
      } else {
        t.values.resize(nbytes / 2);
        for (size_t i = 0; i < t.values.size(); ++i) {
          uint16_t h = 0;
          std::memcpy(&h, src + 2 * i, 2);
          t.values[i] = dtype == "BF16" ? bf16_to_f32(h) : f16_to_f32(h);
        }
      }
      tensors_.emplace(name, std::move(t));
    }
  }

  const Tensor& at(const std::string& name) const {
    const auto it = tensors_.find(name);
    if (it == tensors_.end()) throw std::runtime_error("fixture tensor missing: " + name);
    return it->second;
  }

 private:
  std::map<std::string, Tensor> tensors_;
};

// weight_type: F32 (the BF16 values exactly, multiplied in f32), BF16 (as the checkpoint stores them) or a
// type navee quantizes (Q8_0, ...); norms and the router stay F32 as the converter writes them, and a
// matrix whose rows do not divide into the type's blocks stays F32.
inline void write_dsvl2_text_gguf(const std::filesystem::path& hf_dir, const std::filesystem::path& out,
                                  DType weight_type = DType::F32) {
  std::ifstream cfg_in(hf_dir / "config.json");
  const auto lc = nlohmann::json::parse(cfg_in).at("language_config");
  const SafetensorsF32 st(hf_dir / "model.safetensors");
  const bool mla = lc.value("use_mla", true);
  const std::string a = mla ? "deepseek2" : "deepseek";
  const int n_layer = lc.at("num_hidden_layers");
  const int n_head = lc.at("num_attention_heads");
  const int64_t n_embd = lc.at("hidden_size");
  const int n_expert = lc.at("n_routed_experts");

  gguf::Writer w;
  w.set_string("general.architecture", a);
  w.set_string("general.name", hf_dir.filename().string());
  w.set_u32(a + ".block_count", static_cast<uint32_t>(n_layer));
  w.set_u32(a + ".context_length", lc.at("max_position_embeddings").get<uint32_t>());
  w.set_u32(a + ".embedding_length", static_cast<uint32_t>(n_embd));
  w.set_u32(a + ".feed_forward_length", lc.at("intermediate_size").get<uint32_t>());
  w.set_u32(a + ".attention.head_count", static_cast<uint32_t>(n_head));
  w.set_u32(a + ".attention.head_count_kv", mla ? 1u : lc.at("num_key_value_heads").get<uint32_t>());
  w.set_f32(a + ".rope.freq_base", lc.value("rope_theta", 10000.0f));
  w.set_f32(a + ".attention.layer_norm_rms_epsilon", lc.value("rms_norm_eps", 1e-6f));
  w.set_u32(a + ".vocab_size", lc.at("vocab_size").get<uint32_t>());
  w.set_u32(a + ".leading_dense_block_count", lc.at("first_k_dense_replace").get<uint32_t>());
  w.set_u32(a + ".expert_count", static_cast<uint32_t>(n_expert));
  w.set_u32(a + ".expert_used_count", lc.at("num_experts_per_tok").get<uint32_t>());
  w.set_u32(a + ".expert_shared_count", lc.at("n_shared_experts").get<uint32_t>());
  w.set_u32(a + ".expert_feed_forward_length", lc.at("moe_intermediate_size").get<uint32_t>());
  w.set_f32(a + ".expert_weights_scale", lc.value("routed_scaling_factor", 1.0f));
  w.set_bool(a + ".expert_weights_norm", lc.value("norm_topk_prob", false));
  w.set_u32(a + ".expert_gating_func", 1);
  int nope = 0, rope = 0, v_head = 0, kv_lora = 0;
  if (mla) {
    nope = lc.at("qk_nope_head_dim");
    rope = lc.at("qk_rope_head_dim");
    v_head = lc.at("v_head_dim");
    kv_lora = lc.at("kv_lora_rank");
    w.set_u32(a + ".rope.dimension_count", static_cast<uint32_t>(rope));
    w.set_u32(a + ".attention.kv_lora_rank", static_cast<uint32_t>(kv_lora));
    w.set_u32(a + ".attention.key_length", static_cast<uint32_t>(kv_lora + rope));
    w.set_u32(a + ".attention.value_length", static_cast<uint32_t>(kv_lora));
    w.set_u32(a + ".attention.key_length_mla", static_cast<uint32_t>(nope + rope));
    w.set_u32(a + ".attention.value_length_mla", static_cast<uint32_t>(v_head));
  } else {
    w.set_u32(a + ".rope.dimension_count", static_cast<uint32_t>(n_embd / n_head));
    w.set_string(a + ".rope.scaling.type", "none");
  }

  // ne in ggml order; values row-major with ne[0] contiguous.
  const auto add = [&](const std::string& name, std::vector<int64_t> ne, const std::vector<float>& v, bool keep_f32) {
    DType type = keep_f32 || ne.size() == 1 ? DType::F32 : weight_type;
    if (ne[0] % dtype_info(type).block_elems != 0) type = DType::F32;
    std::vector<std::byte> bytes;
    if (type == DType::F32) {
      bytes.resize(v.size() * 4);
      std::memcpy(bytes.data(), v.data(), bytes.size());
    } else if (type != DType::BF16) {
      const size_t rows = v.size() / static_cast<size_t>(ne[0]), row_bytes = dtype_row_bytes(type, ne[0]);
      bytes.resize(rows * row_bytes);
      for (size_t r = 0; r < rows; ++r)
        if (!quantize_row(type, v.data() + r * static_cast<size_t>(ne[0]), bytes.data() + r * row_bytes, ne[0]))
          throw std::runtime_error("no quantizer for the requested type");
    } else {
      bytes.resize(v.size() * 2);
      for (size_t i = 0; i < v.size(); ++i) {
        const uint16_t h = f32_to_bf16(v[i]);  // exact: the values came from BF16
        std::memcpy(bytes.data() + 2 * i, &h, 2);
      }
    }
    w.add_tensor(name, std::move(ne), type, bytes);
  };
  const auto mat = [&](const std::string& gguf_name, const std::string& hf_name, bool keep_f32 = false) {
    const auto& t = st.at(hf_name);
    std::vector<int64_t> ne(t.shape.rbegin(), t.shape.rend());
    add(gguf_name, ne, t.values, keep_f32);
  };
  const std::string m = "language.model.";
  mat("token_embd.weight", m + "embed_tokens.weight");
  mat("output_norm.weight", m + "norm.weight");
  mat("output.weight", "language.lm_head.weight");
  for (int l = 0; l < n_layer; ++l) {
    const std::string p = "blk." + std::to_string(l) + ".";
    const std::string h = m + "layers." + std::to_string(l) + ".";
    mat(p + "attn_norm.weight", h + "input_layernorm.weight");
    mat(p + "ffn_norm.weight", h + "post_attention_layernorm.weight");
    mat(p + "attn_output.weight", h + "self_attn.o_proj.weight");
    if (mla) {
      mat(p + "attn_q.weight", h + "self_attn.q_proj.weight");
      mat(p + "attn_kv_a_mqa.weight", h + "self_attn.kv_a_proj_with_mqa.weight");
      mat(p + "attn_kv_a_norm.weight", h + "self_attn.kv_a_layernorm.weight");
      const auto& kvb = st.at(h + "self_attn.kv_b_proj.weight").values;  // [H*(nope+v)][kv_lora]
      std::vector<float> k_b(static_cast<size_t>(n_head * kv_lora * nope)), v_b(static_cast<size_t>(n_head * v_head * kv_lora));
      for (int hd = 0; hd < n_head; ++hd)
        for (int c = 0; c < kv_lora; ++c) {
          for (int d = 0; d < nope; ++d)
            k_b[static_cast<size_t>((hd * kv_lora + c) * nope + d)] =
                kvb[static_cast<size_t>((hd * (nope + v_head) + d) * kv_lora + c)];
          for (int d = 0; d < v_head; ++d)
            v_b[static_cast<size_t>((hd * v_head + d) * kv_lora + c)] =
                kvb[static_cast<size_t>((hd * (nope + v_head) + nope + d) * kv_lora + c)];
        }
      add(p + "attn_k_b.weight", {nope, kv_lora, n_head}, k_b, false);
      add(p + "attn_v_b.weight", {kv_lora, v_head, n_head}, v_b, false);
    } else {
      // llama.cpp's DeepseekModel.permute: GGUF row 2i of a head = HF row i, row 2i+1 = HF row i + d/2.
      const int64_t d = n_embd / n_head;
      for (const char* name : {"q_proj", "k_proj"}) {
        const auto& t = st.at(h + "self_attn." + name + ".weight");
        std::vector<float> permuted(t.values.size());
        for (int64_t row = 0; row < t.shape[0]; ++row) {
          const int64_t head = row / d, j = row % d;
          const int64_t src = head * d + (j % 2 == 0 ? j / 2 : j / 2 + d / 2);
          std::copy_n(t.values.begin() + src * n_embd, n_embd, permuted.begin() + row * n_embd);
        }
        add(p + (name[0] == 'q' ? "attn_q.weight" : "attn_k.weight"), {n_embd, t.shape[0]}, permuted, false);
      }
      mat(p + "attn_v.weight", h + "self_attn.v_proj.weight");
    }
    if (l < lc.at("first_k_dense_replace").get<int>()) {
      mat(p + "ffn_gate.weight", h + "mlp.gate_proj.weight");
      mat(p + "ffn_up.weight", h + "mlp.up_proj.weight");
      mat(p + "ffn_down.weight", h + "mlp.down_proj.weight");
      continue;
    }
    mat(p + "ffn_gate_inp.weight", h + "mlp.gate.weight", true);
    for (const char* part : {"gate", "up", "down"}) {
      std::vector<float> stacked;
      std::vector<int64_t> shape;
      for (int e = 0; e < n_expert; ++e) {
        const auto& t = st.at(h + "mlp.experts." + std::to_string(e) + "." + part + "_proj.weight");
        shape = t.shape;
        stacked.insert(stacked.end(), t.values.begin(), t.values.end());
      }
      add(p + "ffn_" + part + "_exps.weight", {shape[1], shape[0], n_expert}, stacked, false);
      mat(p + "ffn_" + part + "_shexp.weight", h + "mlp.shared_experts." + part + "_proj.weight");
    }
  }
  w.write(out);
}

}  // namespace navee::test
