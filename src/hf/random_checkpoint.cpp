// Random DeepSeek-VL2 checkpoints: the tensors and config keys of the real Hugging Face folders (the
// names and shapes convert_deepseek_vl2.cpp takes), filled by random_weights' seeded generator.

#include <navee/hf/random_checkpoint.hpp>

#include <navee/core/atomic_file.hpp>
#include <navee/core/error.hpp>
#include <navee/core/progress.hpp>
#include <navee/core/thread_pool.hpp>
#include <navee/hf/safetensors_write.hpp>

#include "model/random_weights.hpp"
#include "model/tokenizer_bpe.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <vector>

namespace navee::hf {
namespace {

using nlohmann::ordered_json;
using random_weights::Rng;
using random_weights::tensor_seed;

// The 23 canvases of the real processor_config.json ([width, height]).
const std::vector<std::array<int, 2>> kCandidates = {
    {384, 384},  {384, 768},  {768, 384},  {384, 1152}, {1152, 384}, {384, 1536}, {1536, 384}, {768, 768},
    {384, 1920}, {1920, 384}, {384, 2304}, {2304, 384}, {768, 1152}, {1152, 768}, {384, 2688}, {2688, 384},
    {384, 3072}, {3072, 384}, {768, 1536}, {1536, 768}, {384, 3456}, {3456, 384}, {1152, 1152}};

const std::vector<std::string> kSpecialAfterBytes = {"<image>",  "<|ref|>",       "<|/ref|>", "<|det|>",
                                                     "<|/det|>", "<|grounding|>", "<|User|>", "<|Assistant|>"};
constexpr const char* kBos = "<｜begin▁of▁sentence｜>";
constexpr const char* kEos = "<｜end▁of▁sentence｜>";
constexpr const char* kPad = "<｜▁pad▁｜>";

// The candidates as config.json and processor_config.json both list them: [[width, height], ...].
ordered_json candidates_json() {
  ordered_json out = ordered_json::array();
  for (const auto& c : kCandidates) out.push_back({c[0], c[1]});
  return out;
}

int64_t random_vision_ff(const RandomDsvl2Spec& s) { return static_cast<int64_t>(static_cast<double>(s.vision_width) * s.mlp_ratio); }

// Every tensor of the folder, in the reference's state_dict order, with how its values are drawn.
struct Planned {
  std::string name;
  std::vector<int64_t> shape;
  enum class Kind { Matrix, Norm, Bias, Vector } kind;
};

std::vector<Planned> dsvl2_tensor_plan(const RandomDsvl2Spec& s) {
  using K = Planned::Kind;
  std::vector<Planned> t;
  const int64_t E = s.hidden_size, H = s.num_attention_heads;
  const std::string lm = "language.model.";
  t.push_back({lm + "embed_tokens.weight", {s.vocab_size, E}, K::Matrix});
  for (int l = 0; l < s.num_hidden_layers; ++l) {
    const std::string p = fmt::format("{}layers.{}.", lm, l);
    t.push_back({p + "input_layernorm.weight", {E}, K::Norm});
    t.push_back({p + "post_attention_layernorm.weight", {E}, K::Norm});
    if (s.use_mla) {
      const int64_t qk = s.qk_nope_head_dim + s.qk_rope_head_dim;
      t.push_back({p + "self_attn.q_proj.weight", {H * qk, E}, K::Matrix});
      t.push_back({p + "self_attn.kv_a_proj_with_mqa.weight", {s.kv_lora_rank + s.qk_rope_head_dim, E}, K::Matrix});
      t.push_back({p + "self_attn.kv_a_layernorm.weight", {s.kv_lora_rank}, K::Norm});
      t.push_back({p + "self_attn.kv_b_proj.weight", {H * (s.qk_nope_head_dim + s.v_head_dim), s.kv_lora_rank}, K::Matrix});
      t.push_back({p + "self_attn.o_proj.weight", {E, H * s.v_head_dim}, K::Matrix});
    } else {
      for (const char* m : {"q_proj", "k_proj", "v_proj", "o_proj"}) t.push_back({p + "self_attn." + m + ".weight", {E, E}, K::Matrix});
    }
    const auto mlp = [&](const std::string& q, int64_t ff) {
      t.push_back({q + "gate_proj.weight", {ff, E}, K::Matrix});
      t.push_back({q + "up_proj.weight", {ff, E}, K::Matrix});
      t.push_back({q + "down_proj.weight", {E, ff}, K::Matrix});
    };
    if (l < s.first_k_dense_replace) {
      mlp(p + "mlp.", s.intermediate_size);
      continue;
    }
    t.push_back({p + "mlp.gate.weight", {s.n_routed_experts, E}, K::Matrix});
    for (int x = 0; x < s.n_routed_experts; ++x) mlp(fmt::format("{}mlp.experts.{}.", p, x), s.moe_intermediate_size);
    if (s.n_shared_experts > 0) mlp(p + "mlp.shared_experts.", s.moe_intermediate_size * s.n_shared_experts);
  }
  t.push_back({lm + "norm.weight", {E}, K::Norm});
  t.push_back({"language.lm_head.weight", {s.vocab_size, E}, K::Matrix});

  const int64_t w = s.vision_width, ff = random_vision_ff(s);
  t.push_back({"vision.patch_embed.proj.weight", {w, 3, 14, 14}, K::Matrix});
  t.push_back({"vision.patch_embed.proj.bias", {w}, K::Bias});
  t.push_back({"vision.pos_embed", {1, 729, w}, K::Vector});
  for (int b = 0; b < s.vision_layers; ++b) {
    const std::string p = fmt::format("vision.blocks.{}.", b);
    t.push_back({p + "norm1.weight", {w}, K::Norm});
    t.push_back({p + "norm1.bias", {w}, K::Bias});
    t.push_back({p + "attn.qkv.weight", {3 * w, w}, K::Matrix});
    t.push_back({p + "attn.qkv.bias", {3 * w}, K::Bias});
    t.push_back({p + "attn.proj.weight", {w, w}, K::Matrix});
    t.push_back({p + "attn.proj.bias", {w}, K::Bias});
    t.push_back({p + "norm2.weight", {w}, K::Norm});
    t.push_back({p + "norm2.bias", {w}, K::Bias});
    t.push_back({p + "mlp.fc1.weight", {ff, w}, K::Matrix});
    t.push_back({p + "mlp.fc1.bias", {ff}, K::Bias});
    t.push_back({p + "mlp.fc2.weight", {w, ff}, K::Matrix});
    t.push_back({p + "mlp.fc2.bias", {w}, K::Bias});
  }
  t.push_back({"vision.norm.weight", {w}, K::Norm});
  t.push_back({"vision.norm.bias", {w}, K::Bias});
  t.push_back({"projector.layers.0.weight", {E, 4 * w}, K::Matrix});
  t.push_back({"projector.layers.0.bias", {E}, K::Bias});
  t.push_back({"projector.layers.2.weight", {E, E}, K::Matrix});
  t.push_back({"projector.layers.2.bias", {E}, K::Bias});
  t.push_back({"image_newline", {E}, K::Vector});
  t.push_back({"view_seperator", {E}, K::Vector});
  return t;
}

// Values: matrices uniform in +-sqrt(3 / fan_in) (unit-variance outputs, as random_weights does for GGUF
// models), norms 1 +- 0.1, biases +-0.02, free vectors +-0.5. Rows are drawn in parallel from positions of
// the seeded stream, so the file does not depend on the thread count.
void fill_random_tensor(const Planned& p, uint64_t seed, std::span<float> out, ThreadPool& pool) {
  const int64_t cols = p.shape.back();
  int64_t fan_in = cols;
  if (p.shape.size() == 4) fan_in = p.shape[1] * p.shape[2] * p.shape[3];  // the patch conv
  const int64_t rows = static_cast<int64_t>(out.size()) / cols;
  const uint64_t s = tensor_seed(seed, p.name);
  float centre = 0, spread = 0.5f;
  if (p.kind == Planned::Kind::Matrix) spread = std::sqrt(3.0f / static_cast<float>(p.shape.size() == 4 ? fan_in : cols));
  if (p.kind == Planned::Kind::Norm) centre = 1.0f, spread = 0.1f;
  if (p.kind == Planned::Kind::Bias) spread = 0.02f;
  pool.parallel_for(rows, 64, [&](int64_t b, int64_t e) {
    Rng rng = Rng::at(s, static_cast<uint64_t>(b * cols));
    for (int64_t i = b * cols; i < e * cols; ++i) out[static_cast<size_t>(i)] = centre + spread * rng.symmetric();
  });
}

ordered_json dsvl2_config_json(const RandomDsvl2Spec& s) {
  ordered_json lang = {{"architectures", {"DeepseekV2ForCausalLM"}},
                       {"bos_token_id", 0},
                       {"eos_token_id", 1},
                       {"first_k_dense_replace", s.first_k_dense_replace},
                       {"hidden_size", s.hidden_size},
                       {"intermediate_size", s.intermediate_size},
                       {"max_position_embeddings", 4096},
                       {"model_type", "deepseek_v2"},
                       {"moe_intermediate_size", s.moe_intermediate_size},
                       {"n_group", 1},
                       {"n_routed_experts", s.n_routed_experts},
                       {"n_shared_experts", s.n_shared_experts},
                       {"num_attention_heads", s.num_attention_heads},
                       {"num_experts_per_tok", s.num_experts_per_tok},
                       {"num_hidden_layers", s.num_hidden_layers},
                       {"num_key_value_heads", s.num_attention_heads},
                       {"topk_group", 1},
                       {"topk_method", "greedy"},
                       {"torch_dtype", "bfloat16"},
                       {"vocab_size", s.vocab_size}};
  if (s.use_mla) {
    lang["q_lora_rank"] = nullptr;
    lang["kv_lora_rank"] = s.kv_lora_rank;
    lang["qk_nope_head_dim"] = s.qk_nope_head_dim;
    lang["qk_rope_head_dim"] = s.qk_rope_head_dim;
    lang["v_head_dim"] = s.v_head_dim;
  } else {
    lang["use_mla"] = false;
    lang["kv_lora_rank"] = nullptr;
    lang["q_lora_rank"] = nullptr;
    lang["qk_nope_head_dim"] = 0;
    lang["qk_rope_head_dim"] = 0;
    lang["v_head_dim"] = 0;
  }
  return {{"candidate_resolutions", candidates_json()},
          {"global_view_pos", "head"},
          {"language_config", lang},
          {"model_type", "deepseek_vl_v2"},
          {"projector_config", {{"input_dim", s.vision_width}, {"model_type", "mlp_projector"}, {"n_embed", s.hidden_size}}},
          {"tile_tag", "2D"},
          {"torch_dtype", "bfloat16"},
          {"transformers_version", "4.38.2"},
          {"vision_config",
           {{"layers", s.vision_layers},
            {"mlp_ratio", s.mlp_ratio},
            {"model_name", "siglip_so400m_patch14_384"},
            {"model_type", "vision"},
            {"patch_size", 14},
            {"width", s.vision_width},
            {"heads", s.vision_heads}}}};
}

// Byte-level BPE with the 256 byte symbols and no merges: every text tokenises (one token per byte).
ordered_json byte_level_tokenizer_json() {
  ordered_json vocab = ordered_json::object();
  vocab[kBos] = 0;
  vocab[kEos] = 1;
  vocab[kPad] = 2;
  for (int b = 0; b < 256; ++b) vocab[tokenizer_detail::byte_to_unicode(static_cast<uint8_t>(b))] = 3 + b;
  const auto added = [](int id, const std::string& content) {
    return ordered_json{{"id", id},         {"content", content}, {"single_word", false}, {"lstrip", false},
                        {"rstrip", false}, {"normalized", false}, {"special", true}};
  };
  ordered_json added_tokens = {added(0, kBos), added(1, kEos), added(2, kPad)};
  for (size_t i = 0; i < kSpecialAfterBytes.size(); ++i) added_tokens.push_back(added(259 + static_cast<int>(i), kSpecialAfterBytes[i]));
  return {{"version", "1.0"},
          {"truncation", nullptr},
          {"padding", nullptr},
          {"added_tokens", added_tokens},
          {"normalizer", nullptr},
          {"pre_tokenizer",
           {{"type", "Sequence"},
            {"pretokenizers",
             {{{"type", "Split"}, {"pattern", {{"Regex", "[\r\n]"}}}, {"behavior", "Isolated"}, {"invert", false}},
              {{"type", "ByteLevel"}, {"add_prefix_space", false}, {"trim_offsets", true}, {"use_regex", false}}}}}},
          {"post_processor", nullptr},
          {"decoder", {{"type", "ByteLevel"}, {"add_prefix_space", true}, {"trim_offsets", true}, {"use_regex", true}}},
          {"model",
           {{"type", "BPE"},
            {"dropout", nullptr},
            {"unk_token", nullptr},
            {"continuing_subword_prefix", nullptr},
            {"end_of_word_suffix", nullptr},
            {"fuse_unk", false},
            {"byte_fallback", false},
            {"ignore_merges", false},
            {"vocab", vocab},
            {"merges", ordered_json::array()}}}};
}

}  // namespace

RandomDsvl2Spec random_dsvl2_preset(std::string_view name) {
  RandomDsvl2Spec s;
  const auto so400m = [&] { s.vision_width = 1152, s.vision_layers = 27, s.vision_heads = 16; };
  if (name == "vl2-tiny") {
    s.name = "DeepSeek-VL2-Tiny-shape";
    s.vocab_size = 129280, s.hidden_size = 1280, s.intermediate_size = 6848, s.moe_intermediate_size = 896;
    s.num_hidden_layers = 12, s.num_attention_heads = 10, s.n_routed_experts = 64, s.num_experts_per_tok = 6;
    so400m();
  } else if (name == "vl2-small") {
    s.name = "DeepSeek-VL2-Small-shape";
    s.vocab_size = 102400, s.hidden_size = 2048, s.intermediate_size = 10944, s.moe_intermediate_size = 1408;
    s.num_hidden_layers = 27, s.num_attention_heads = 16, s.n_routed_experts = 64, s.num_experts_per_tok = 6;
    s.use_mla = true, s.kv_lora_rank = 512, s.qk_nope_head_dim = 128, s.qk_rope_head_dim = 64, s.v_head_dim = 128;
    so400m();
  } else if (name == "tiny") {
    s.name = "tiny-dsvl2-shape";
  } else {
    fail("unknown DeepSeek-VL2 shape '{}': expected tiny, vl2-tiny or vl2-small", name);
  }
  return s;
}

int64_t random_dsvl2_parameters(const RandomDsvl2Spec& s) {
  int64_t n = 0;
  for (const Planned& p : dsvl2_tensor_plan(s)) {
    int64_t e = 1;
    for (const int64_t d : p.shape) e *= d;
    n += e;
  }
  return n;
}

void write_random_dsvl2_folder(const std::filesystem::path& dir, const RandomDsvl2Spec& s) {
  if (s.hidden_size <= 0 || s.num_attention_heads <= 0 || s.hidden_size % s.num_attention_heads != 0)
    fail("random DeepSeek-VL2 '{}': {} heads do not divide hidden_size {}", s.name, s.num_attention_heads, s.hidden_size);
  if (s.vision_heads <= 0 || s.vision_width % s.vision_heads != 0)
    fail("random DeepSeek-VL2 '{}': {} vision heads do not divide width {}", s.name, s.vision_heads, s.vision_width);
  if (s.vocab_size < 259 + static_cast<int64_t>(kSpecialAfterBytes.size()))
    fail("random DeepSeek-VL2 '{}': vocab_size {} is smaller than the tokenizer's {} tokens", s.name, s.vocab_size,
         259 + kSpecialAfterBytes.size());
  if (s.num_experts_per_tok <= 0 || s.num_experts_per_tok > s.n_routed_experts)
    fail("random DeepSeek-VL2 '{}': top-{} of {} experts", s.name, s.num_experts_per_tok, s.n_routed_experts);
  std::filesystem::create_directories(dir);
  write_text_file_atomically(dir / "config.json", dsvl2_config_json(s).dump(1) + "\n");
  write_text_file_atomically(dir / "tokenizer.json", byte_level_tokenizer_json().dump() + "\n");
  const ordered_json tokenizer_config = {{"add_bos_token", true}, {"add_eos_token", false},
                                         {"bos_token", kBos},     {"eos_token", kEos},
                                         {"pad_token", kPad},     {"unk_token", nullptr},
                                         {"model_max_length", 16384}, {"tokenizer_class", "LlamaTokenizerFast"}};
  write_text_file_atomically(dir / "tokenizer_config.json", tokenizer_config.dump(1) + "\n");
  const ordered_json special = {{"bos_token", kBos}, {"eos_token", kEos}, {"pad_token", kPad},
                                {"additional_special_tokens", kSpecialAfterBytes}};
  write_text_file_atomically(dir / "special_tokens_map.json", special.dump(1) + "\n");
  const ordered_json processor = {{"candidate_resolutions", candidates_json()}, {"downsample_ratio", 2},
                                  {"image_mean", {0.5, 0.5, 0.5}},      {"image_std", {0.5, 0.5, 0.5}},
                                  {"image_token", "<image>"},           {"normalize", true},
                                  {"pad_token", kPad},                  {"patch_size", 14},
                                  {"processor_class", "DeepseekVLV2Processor"}};
  write_text_file_atomically(dir / "processor_config.json", processor.dump(1) + "\n");

  const std::vector<Planned> planned = dsvl2_tensor_plan(s);
  ThreadPool pool(0);
  Progress progress(fmt::format("writing {}", (dir / "model.safetensors").string()), static_cast<int64_t>(planned.size()),
                    "tensors");
  std::vector<StTensorToWrite> tensors;
  tensors.reserve(planned.size());
  for (const Planned& p : planned)
    tensors.push_back({p.name, p.shape, [&, p](std::span<float> out) {
                         fill_random_tensor(p, s.seed, out, pool);
                         progress.advance();
                       }});
  write_safetensors_bf16(dir / "model.safetensors", tensors);
  progress.finish();
}

}  // namespace navee::hf
