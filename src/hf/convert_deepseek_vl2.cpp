// convert_deepseek_vl2: the checkpoint's tensors into the two GGUF files of docs/deepseek-vl2.md. Every
// source tensor is taken by name with the shape the config implies (or the conversion stops naming it);
// tensor data is produced while the file is written, one tensor at a time, straight from the map.

#include <navee/hf/convert.hpp>

#include <navee/core/error.hpp>
#include <navee/core/quant.hpp>
#include <navee/gguf/writer.hpp>
#include <navee/hf/deepseek_vl2_config.hpp>
#include <navee/hf/safetensors.hpp>
#include <navee/hf/tokenizer_json.hpp>

#include <fmt/format.h>

#include <functional>
#include <set>

namespace navee::hf {
namespace {

using Values = std::function<std::vector<float>()>;

// The checkpoint, handing out tensors by name after checking their shape, and remembering which were used.
class Source {
 public:
  explicit Source(const SafetensorsModel& m) : m_(m) {}

  const StTensor& take(const std::string& name, const std::vector<int64_t>& shape) {
    const StTensor& t = m_.require(name);
    if (t.shape != shape)
      fail("{}: tensor '{}' has shape {}, expected [{}] from config.json", *t.file, name, t.shape_string(),
           fmt::join(shape, ", "));
    used_.insert(name);
    return t;
  }
  bool has(const std::string& name) const { return m_.find(name) != nullptr; }

  // Every checkpoint tensor must have gone somewhere, except those under the `ignored` prefixes.
  void check_all_used(const std::vector<std::string>& ignored) const {
    for (const StTensor* t : m_.tensors()) {
      if (used_.count(t->name) != 0) continue;
      bool skip = false;
      for (const auto& p : ignored) skip = skip || t->name.compare(0, p.size(), p) == 0;
      if (!skip)
        fail("{}: tensor '{}' {} has no place in the DeepSeek-VL2 layout (a different model, or a config that does "
             "not describe this checkpoint)",
             *t->file, t->name, t->shape_string());
    }
  }

 private:
  const SafetensorsModel& m_;
  std::set<std::string> used_;
};

class Out {
 public:
  explicit Out(DType matrix_type) : matrix_type_(matrix_type) {}
  gguf::Writer w;
  size_t tensors = 0;
  uint64_t bytes = 0;

  // ne in ggml order; `values` yields all elements in that (row-major over reversed ne) order.
  void add(const std::string& name, std::vector<int64_t> ne, Values values, bool force_f32 = false) {
    const DType type = (force_f32 || ne.size() == 1) ? DType::F32 : matrix_type_;
    const int64_t n0 = ne[0];
    int64_t n = 1;
    for (const int64_t d : ne) n *= d;
    w.add_tensor_source(name, ne, type, [name, type, n0, n, values = std::move(values)](std::span<std::byte> dst) {
      const std::vector<float> v = values();
      if (static_cast<int64_t>(v.size()) != n) fail("convert: tensor '{}' produced {} values, expected {}", name, v.size(), n);
      const size_t row_bytes = dtype_row_bytes(type, n0);
      for (int64_t r = 0; r * n0 < n; ++r) {
        if (!quantize_row(type, v.data() + r * n0, dst.data() + static_cast<size_t>(r) * row_bytes, n0))
          fail("convert: no encoder for {}", dtype_name(type));
      }
    });
    ++tensors;
    bytes += dtype_row_bytes(type, n0) * static_cast<uint64_t>(n / n0);
  }

  // A PyTorch [out, in] (or any N-d) tensor as it is: ggml's ne is the shape reversed.
  void add_as_is(Source& src, const std::string& gguf_name, const std::string& hf_name, const std::vector<int64_t>& shape,
                 bool force_f32 = false) {
    const StTensor& t = src.take(hf_name, shape);
    add(gguf_name, std::vector<int64_t>(shape.rbegin(), shape.rend()), [&t] { return t.to_f32(); }, force_f32);
  }

 private:
  DType matrix_type_;
};

// llama.cpp's DeepseekModel.permute for NORM (interleaved) rope: within each head of `d` rows, output row
// 2i+s is input row s*d/2+i, so that pairs (2i, 2i+1) hold what rotate-half pairs (i, i+d/2).
std::vector<float> permute_rope_rows(const std::vector<float>& in, int64_t n_head, int64_t d, int64_t cols) {
  std::vector<float> out(in.size());
  for (int64_t h = 0; h < n_head; ++h)
    for (int64_t i = 0; i < d / 2; ++i)
      for (int64_t s = 0; s < 2; ++s) {
        const float* from = in.data() + ((h * d) + s * (d / 2) + i) * cols;
        std::copy(from, from + cols, out.data() + ((h * d) + 2 * i + s) * cols);
      }
  return out;
}

void write_text_metadata(gguf::Writer& w, const DeepseekV2TextConfig& c, const std::string& arch, const std::string& name,
                         DType type) {
  const auto u32 = [](int64_t v) { return static_cast<uint32_t>(v); };
  const std::string a = arch + ".";
  w.set_string("general.architecture", arch);
  w.set_string("general.name", name);
  w.set_u32("general.file_type", llama_file_type(type));
  w.set_u32(a + "block_count", u32(c.num_hidden_layers));
  w.set_u32(a + "context_length", u32(c.max_position_embeddings));
  w.set_u32(a + "embedding_length", u32(c.hidden_size));
  w.set_u32(a + "feed_forward_length", u32(c.intermediate_size));
  w.set_u32(a + "attention.head_count", u32(c.num_attention_heads));
  w.set_u32(a + "attention.head_count_kv", c.use_mla ? 1u : u32(c.num_key_value_heads));
  w.set_f32(a + "rope.freq_base", static_cast<float>(c.rope_theta));
  w.set_f32(a + "attention.layer_norm_rms_epsilon", static_cast<float>(c.rms_norm_eps));
  w.set_u32(a + "vocab_size", u32(c.vocab_size));
  w.set_u32(a + "rope.dimension_count", u32(c.use_mla ? c.qk_rope_head_dim : c.head_dim()));
  w.set_u32(a + "leading_dense_block_count", u32(c.n_dense_layers()));
  if (c.n_routed_experts > 0) {
    w.set_u32(a + "expert_count", u32(c.n_routed_experts));
    w.set_u32(a + "expert_used_count", u32(c.num_experts_per_tok));
    w.set_u32(a + "expert_shared_count", u32(c.n_shared_experts));
    w.set_u32(a + "expert_feed_forward_length", u32(c.moe_intermediate_size));
    w.set_f32(a + "expert_weights_scale", static_cast<float>(c.routed_scaling_factor));
    w.set_bool(a + "expert_weights_norm", c.norm_topk_prob);
    w.set_u32(a + "expert_gating_func", c.scoring_func == "sigmoid" ? 2u : 1u);
  }
  if (!c.use_mla) {
    w.set_string(a + "rope.scaling.type", "none");
  } else {
    if (c.q_lora_rank) w.set_u32(a + "attention.q_lora_rank", u32(*c.q_lora_rank));
    w.set_u32(a + "attention.kv_lora_rank", u32(c.kv_lora_rank));
    w.set_u32(a + "attention.key_length", u32(c.kv_lora_rank + c.qk_rope_head_dim));
    w.set_u32(a + "attention.value_length", u32(c.kv_lora_rank));
    w.set_u32(a + "attention.key_length_mla", u32(c.qk_nope_head_dim + c.qk_rope_head_dim));
    w.set_u32(a + "attention.value_length_mla", u32(c.v_head_dim));
  }
  w.set_string("navee.prompt_template", "deepseek-vl2");
}

void add_text_tensors(Out& out, Source& src, const DeepseekV2TextConfig& c) {
  const int64_t E = c.hidden_size, V = c.vocab_size, H = c.num_attention_heads;
  const std::string lp = "language.model.";
  out.add_as_is(src, "token_embd.weight", lp + "embed_tokens.weight", {V, E});
  out.add_as_is(src, "output_norm.weight", lp + "norm.weight", {E});
  if (!c.tie_word_embeddings || src.has("language.lm_head.weight"))
    out.add_as_is(src, "output.weight", "language.lm_head.weight", {V, E});

  for (int64_t i = 0; i < c.num_hidden_layers; ++i) {
    const std::string p = fmt::format("{}layers.{}.", lp, i);
    const std::string b = fmt::format("blk.{}.", i);
    out.add_as_is(src, b + "attn_norm.weight", p + "input_layernorm.weight", {E});
    out.add_as_is(src, b + "ffn_norm.weight", p + "post_attention_layernorm.weight", {E});
    if (!c.use_mla) {
      const int64_t d = c.head_dim(), Hkv = c.num_key_value_heads;
      const StTensor& q = src.take(p + "self_attn.q_proj.weight", {H * d, E});
      const StTensor& k = src.take(p + "self_attn.k_proj.weight", {Hkv * d, E});
      out.add(b + "attn_q.weight", {E, H * d}, [&q, H, d, E] { return permute_rope_rows(q.to_f32(), H, d, E); });
      out.add(b + "attn_k.weight", {E, Hkv * d}, [&k, Hkv, d, E] { return permute_rope_rows(k.to_f32(), Hkv, d, E); });
      out.add_as_is(src, b + "attn_v.weight", p + "self_attn.v_proj.weight", {Hkv * d, E});
      out.add_as_is(src, b + "attn_output.weight", p + "self_attn.o_proj.weight", {E, H * d});
    } else {
      const int64_t nope = c.qk_nope_head_dim, rope = c.qk_rope_head_dim, vd = c.v_head_dim, r = c.kv_lora_rank;
      if (c.q_lora_rank) {
        const int64_t ql = *c.q_lora_rank;
        out.add_as_is(src, b + "attn_q_a.weight", p + "self_attn.q_a_proj.weight", {ql, E});
        out.add_as_is(src, b + "attn_q_a_norm.weight", p + "self_attn.q_a_layernorm.weight", {ql});
        out.add_as_is(src, b + "attn_q_b.weight", p + "self_attn.q_b_proj.weight", {H * (nope + rope), ql});
      } else {
        out.add_as_is(src, b + "attn_q.weight", p + "self_attn.q_proj.weight", {H * (nope + rope), E});
      }
      out.add_as_is(src, b + "attn_kv_a_mqa.weight", p + "self_attn.kv_a_proj_with_mqa.weight", {r + rope, E});
      out.add_as_is(src, b + "attn_kv_a_norm.weight", p + "self_attn.kv_a_layernorm.weight", {r});
      // kv_b_proj [H*(nope+v), r] viewed [H, nope+v, r]: k_b = rows 0..nope of each head transposed to
      // [H, r, nope]; v_b = rows nope..nope+v as they are, [H, v, r] (llama.cpp's split for absorbed MLA).
      const StTensor& kvb = src.take(p + "self_attn.kv_b_proj.weight", {H * (nope + vd), r});
      out.add(b + "attn_k_b.weight", {nope, r, H}, [&kvb, H, nope, vd, r] {
        const auto in = kvb.to_f32();
        std::vector<float> o(static_cast<size_t>(H * r * nope));
        for (int64_t h = 0; h < H; ++h)
          for (int64_t j = 0; j < nope; ++j)
            for (int64_t x = 0; x < r; ++x) o[static_cast<size_t>((h * r + x) * nope + j)] = in[static_cast<size_t>((h * (nope + vd) + j) * r + x)];
        return o;
      });
      out.add(b + "attn_v_b.weight", {r, vd, H}, [&kvb, H, nope, vd, r] {
        const auto in = kvb.to_f32();
        std::vector<float> o;
        o.reserve(static_cast<size_t>(H * vd * r));
        for (int64_t h = 0; h < H; ++h) {
          const float* from = in.data() + (h * (nope + vd) + nope) * r;
          o.insert(o.end(), from, from + vd * r);
        }
        return o;
      });
      out.add_as_is(src, b + "attn_output.weight", p + "self_attn.o_proj.weight", {E, H * vd});
    }

    if (i < c.n_dense_layers()) {
      const int64_t F = c.intermediate_size;
      out.add_as_is(src, b + "ffn_gate.weight", p + "mlp.gate_proj.weight", {F, E});
      out.add_as_is(src, b + "ffn_up.weight", p + "mlp.up_proj.weight", {F, E});
      out.add_as_is(src, b + "ffn_down.weight", p + "mlp.down_proj.weight", {E, F});
      continue;
    }
    const int64_t X = c.n_routed_experts, Fe = c.moe_intermediate_size;
    out.add_as_is(src, b + "ffn_gate_inp.weight", p + "mlp.gate.weight", {X, E}, true);
    if (src.has(p + "mlp.gate.e_score_correction_bias"))
      out.add_as_is(src, b + "exp_probs_b.bias", p + "mlp.gate.e_score_correction_bias", {X});
    for (const auto& [gguf_part, hf_part, rows, cols] :
         {std::tuple{"gate", "gate_proj", Fe, E}, std::tuple{"up", "up_proj", Fe, E}, std::tuple{"down", "down_proj", E, Fe}}) {
      std::vector<const StTensor*> experts;
      for (int64_t e = 0; e < X; ++e)
        experts.push_back(&src.take(fmt::format("{}mlp.experts.{}.{}.weight", p, e, hf_part), {rows, cols}));
      out.add(fmt::format("{}ffn_{}_exps.weight", b, gguf_part), {cols, rows, X}, [experts] {
        std::vector<float> all;
        for (const StTensor* t : experts) {
          const auto v = t->to_f32();
          all.insert(all.end(), v.begin(), v.end());
        }
        return all;
      });
    }
    if (c.n_shared_experts > 0) {
      const int64_t Fs = Fe * c.n_shared_experts;
      out.add_as_is(src, b + "ffn_gate_shexp.weight", p + "mlp.shared_experts.gate_proj.weight", {Fs, E});
      out.add_as_is(src, b + "ffn_up_shexp.weight", p + "mlp.shared_experts.up_proj.weight", {Fs, E});
      out.add_as_is(src, b + "ffn_down_shexp.weight", p + "mlp.shared_experts.down_proj.weight", {E, Fs});
    }
  }
}

void write_mmproj_metadata(gguf::Writer& w, const DeepseekVl2Config& cfg, const std::string& name, DType type) {
  const auto& v = cfg.vision;
  const auto u32 = [](int64_t x) { return static_cast<uint32_t>(x); };
  const auto f32s = [](const float* p) {
    gguf::Array a;
    a.element_type = gguf::ValueType::FLOAT32;
    for (int i = 0; i < 3; ++i) a.items.push_back(gguf::Value{p[i]});
    return gguf::Value{std::move(a)};
  };
  w.set_string("general.architecture", "clip");
  w.set_string("general.name", name);
  w.set_u32("general.file_type", llama_file_type(type));
  w.set_string("clip.projector_type", "deepseek-vl2");
  w.set_bool("clip.has_vision_encoder", true);
  w.set_bool("clip.has_text_encoder", false);
  w.set_bool("clip.has_llava_projector", false);
  w.set_bool("clip.use_gelu", true);
  w.set_u32("clip.vision.image_size", u32(v.image_size));
  w.set_u32("clip.vision.patch_size", u32(v.patch_size));
  w.set_u32("clip.vision.embedding_length", u32(v.width));
  w.set_u32("clip.vision.feed_forward_length", u32(v.n_ff()));
  w.set_u32("clip.vision.block_count", u32(v.layers));
  w.set_u32("clip.vision.attention.head_count", u32(v.heads));
  w.set_f32("clip.vision.attention.layer_norm_epsilon", 1e-6f);
  w.set_u32("clip.vision.projection_dim", u32(cfg.projector.n_embed));
  w.set("clip.vision.image_mean", f32s(cfg.image_mean));
  w.set("clip.vision.image_std", f32s(cfg.image_std));
  gguf::Array res;
  res.element_type = gguf::ValueType::INT32;
  for (const auto& [rw, rh] : cfg.candidate_resolutions) {
    res.items.push_back(gguf::Value{static_cast<int32_t>(rw)});
    res.items.push_back(gguf::Value{static_cast<int32_t>(rh)});
  }
  w.set("clip.vision.deepseek_vl2.candidate_resolutions", gguf::Value{std::move(res)});
  gguf::Array pad;
  pad.element_type = gguf::ValueType::INT32;
  for (const int c : cfg.pad_color) pad.items.push_back(gguf::Value{static_cast<int32_t>(c)});
  w.set("clip.vision.deepseek_vl2.pad_color", gguf::Value{std::move(pad)});
  w.set_u32("clip.vision.deepseek_vl2.downsample_ratio", u32(cfg.projector.downsample_ratio));
  w.set_string("clip.vision.deepseek_vl2.tile_tag", cfg.tile_tag);
  w.set_string("clip.vision.deepseek_vl2.global_view_pos", cfg.global_view_pos);
}

void add_mmproj_tensors(Out& out, Source& src, const DeepseekVl2Config& cfg) {
  const auto& v = cfg.vision;
  const int64_t w = v.width, p = v.patch_size, g = v.grid(), ff = v.n_ff();
  const int64_t n = cfg.projector.n_embed, r = cfg.projector.downsample_ratio;
  if (cfg.projector.input_dim != w)
    fail("config.json: projector_config.input_dim {} differs from vision_config.width {}", cfg.projector.input_dim, w);
  if (n != cfg.text.hidden_size)
    fail("config.json: projector_config.n_embed {} differs from language_config.hidden_size {} (the image rows replace "
         "token embeddings)",
         n, cfg.text.hidden_size);
  const StTensor& patch = src.take("vision.patch_embed.proj.weight", {w, 3, p, p});
  out.add("v.patch_embd.weight", {p, p, 3, w}, [&patch] { return patch.to_f32(); }, true);
  out.add_as_is(src, "v.patch_embd.bias", "vision.patch_embed.proj.bias", {w});
  const StTensor& pos = src.take("vision.pos_embed", {1, g * g, w});
  out.add("v.position_embd.weight", {w, g * g}, [&pos] { return pos.to_f32(); }, true);
  for (int64_t i = 0; i < v.layers; ++i) {
    const std::string s = fmt::format("vision.blocks.{}.", i);
    const std::string d = fmt::format("v.blk.{}.", i);
    out.add_as_is(src, d + "ln1.weight", s + "norm1.weight", {w});
    out.add_as_is(src, d + "ln1.bias", s + "norm1.bias", {w});
    const StTensor& qkv = src.take(s + "attn.qkv.weight", {3 * w, w});
    const StTensor& qkv_b = src.take(s + "attn.qkv.bias", {3 * w});
    const char* parts[] = {"attn_q", "attn_k", "attn_v"};
    for (int64_t k = 0; k < 3; ++k) {
      out.add(d + parts[k] + ".weight", {w, w}, [&qkv, k, w] {
        const auto all = qkv.to_f32();
        return std::vector<float>(all.begin() + k * w * w, all.begin() + (k + 1) * w * w);
      });
      out.add(d + parts[k] + ".bias", {w}, [&qkv_b, k, w] {
        const auto all = qkv_b.to_f32();
        return std::vector<float>(all.begin() + k * w, all.begin() + (k + 1) * w);
      });
    }
    out.add_as_is(src, d + "attn_out.weight", s + "attn.proj.weight", {w, w});
    out.add_as_is(src, d + "attn_out.bias", s + "attn.proj.bias", {w});
    out.add_as_is(src, d + "ln2.weight", s + "norm2.weight", {w});
    out.add_as_is(src, d + "ln2.bias", s + "norm2.bias", {w});
    out.add_as_is(src, d + "ffn_up.weight", s + "mlp.fc1.weight", {ff, w});
    out.add_as_is(src, d + "ffn_up.bias", s + "mlp.fc1.bias", {ff});
    out.add_as_is(src, d + "ffn_down.weight", s + "mlp.fc2.weight", {w, ff});
    out.add_as_is(src, d + "ffn_down.bias", s + "mlp.fc2.bias", {w});
  }
  out.add_as_is(src, "v.post_ln.weight", "vision.norm.weight", {w});
  out.add_as_is(src, "v.post_ln.bias", "vision.norm.bias", {w});
  out.add_as_is(src, "mm.0.weight", "projector.layers.0.weight", {n, w * r * r});
  out.add_as_is(src, "mm.0.bias", "projector.layers.0.bias", {n});
  out.add_as_is(src, "mm.2.weight", "projector.layers.2.weight", {n, n});
  out.add_as_is(src, "mm.2.bias", "projector.layers.2.bias", {n});
  out.add_as_is(src, "v.image_newline", "image_newline", {n});
  out.add_as_is(src, "v.view_seperator", "view_seperator", {n});
}

void check_float_type(DType t, const char* what) {
  if (t != DType::F32 && t != DType::F16 && t != DType::BF16)
    fail("convert: {} type {} is not f32, f16 or bf16", what, dtype_name(t));
}

}  // namespace

uint32_t llama_file_type(DType type) {
  switch (type) {
    case DType::F32: return 0;
    case DType::F16: return 1;
    case DType::BF16: return 32;
    default: fail("convert: no llama.cpp file type for {}", dtype_name(type));
  }
}

ConvertSummary convert_deepseek_vl2(const ConvertOptions& o) {
  check_float_type(o.text_type, "text");
  check_float_type(o.mmproj_type, "mmproj");
  const DeepseekVl2Config cfg = DeepseekVl2Config::from_dir(o.hf_dir);
  const BpeTokenizerData tok = read_hf_bpe_tokenizer(o.hf_dir, cfg.text.vocab_size);
  if (static_cast<int64_t>(tok.tokens.size()) > cfg.text.vocab_size)
    fail("{}: the tokenizer defines ids up to {}, beyond language_config.vocab_size {} (no embedding rows for them)",
         (o.hf_dir / "tokenizer.json").string(), tok.tokens.size() - 1, cfg.text.vocab_size);
  const SafetensorsModel model = SafetensorsModel::open(o.hf_dir);
  std::string name = std::filesystem::absolute(o.hf_dir).lexically_normal().filename().string();
  if (name.empty()) name = std::filesystem::absolute(o.hf_dir).lexically_normal().parent_path().filename().string();

  Source src(model);
  ConvertSummary summary;
  summary.arch = cfg.text.use_mla ? "deepseek2" : "deepseek";

  Out text(o.text_type);
  write_text_metadata(text.w, cfg.text, summary.arch, name, o.text_type);
  write_bpe_tokenizer(text.w, tok);
  add_text_tensors(text, src, cfg.text);

  Out mmproj(o.mmproj_type);
  const bool with_mmproj = !o.mmproj_out.empty();
  if (with_mmproj) {
    write_mmproj_metadata(mmproj.w, cfg, name, o.mmproj_type);
    add_mmproj_tensors(mmproj, src, cfg);
    src.check_all_used({"vision.attn_pool."});  // timm's MAP head: DeepSeek-VL2 never runs it
  } else {
    src.check_all_used({"vision.", "projector.", "image_newline", "view_seperator"});
  }

  text.w.write(o.text_out);
  summary.text_tensors = text.tensors;
  summary.text_bytes = text.bytes;
  if (with_mmproj) {
    mmproj.w.write(o.mmproj_out);
    summary.mmproj_tensors = mmproj.tensors;
    summary.mmproj_bytes = mmproj.bytes;
  }
  return summary;
}

}  // namespace navee::hf
