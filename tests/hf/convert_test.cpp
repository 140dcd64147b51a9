// navee's DeepSeek-VL2 converter on the shared fixture folders: the layout of docs/deepseek-vl2.md (keys,
// names, shapes), tensor values against the checkpoint through each transform (q/k rope permutation,
// kv_b split, expert stacking, qkv split), a sharded copy of the folder converting to the same bytes, and
// malformed config.json cases.

#include "hf/safetensors_builder.hpp"
#include "support/error_text.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#include <navee/core/quant.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/hf/convert.hpp>
#include <navee/hf/deepseek_vl2_config.hpp>
#include <navee/hf/safetensors.hpp>
#include <navee/model/tokenizer.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace navee::hf {
namespace {

const std::string kFixtures = "fixtures/models/deepseek-vl2/";

std::vector<float> gguf_values(const gguf::Reader& r, const std::string& name) {
  const gguf::TensorInfo& t = r.require_tensor(name);
  std::vector<float> v(static_cast<size_t>(t.n_elements()));
  dequantize_row(t.type, r.tensor_data(t).data(), v.data(), t.n_elements());
  return v;
}

struct Converted {
  test::TempDir dir;
  std::shared_ptr<const gguf::Reader> text, mmproj;
  ConvertSummary summary;
};

std::unique_ptr<Converted> convert_fixture(const std::string& name, DType type = DType::BF16) {
  auto c = std::make_unique<Converted>();
  ConvertOptions o;
  o.hf_dir = test::shared_path(kFixtures + name);
  o.text_out = c->dir / "text.gguf";
  o.mmproj_out = c->dir / "mmproj.gguf";
  o.text_type = type;
  o.mmproj_type = type == DType::BF16 ? DType::F16 : type;
  c->summary = convert_deepseek_vl2(o);
  c->text = gguf::Reader::open(o.text_out);
  c->mmproj = gguf::Reader::open(o.mmproj_out);
  return c;
}

TEST(ConvertDeepseekVl2, MhaCheckpointBecomesLlamaCppDeepseek) {
  NAVEE_REQUIRE_SHARED(kFixtures + "tiny-dsvl2-mha/model.safetensors");
  const auto c = convert_fixture("tiny-dsvl2-mha", DType::F32);
  const gguf::Reader& t = *c->text;
  EXPECT_EQ(c->summary.arch, "deepseek");
  EXPECT_EQ(t.require_string("general.architecture"), "deepseek");
  EXPECT_EQ(t.require_int("general.file_type"), 0);
  EXPECT_EQ(t.require_int("deepseek.block_count"), 4);
  EXPECT_EQ(t.require_int("deepseek.embedding_length"), 128);
  EXPECT_EQ(t.require_int("deepseek.feed_forward_length"), 320);
  EXPECT_EQ(t.require_int("deepseek.attention.head_count"), 4);
  EXPECT_EQ(t.require_int("deepseek.attention.head_count_kv"), 4);
  EXPECT_EQ(t.require_int("deepseek.rope.dimension_count"), 32);
  EXPECT_EQ(t.require_int("deepseek.leading_dense_block_count"), 1);
  EXPECT_EQ(t.require_int("deepseek.expert_count"), 8);
  EXPECT_EQ(t.require_int("deepseek.expert_used_count"), 2);
  EXPECT_EQ(t.require_int("deepseek.expert_shared_count"), 2);
  EXPECT_EQ(t.require_int("deepseek.expert_feed_forward_length"), 32);
  EXPECT_EQ(t.require_int("deepseek.vocab_size"), 768);
  EXPECT_EQ(t.require_int("deepseek.expert_gating_func"), 1);
  EXPECT_EQ(t.get_bool("deepseek.expert_weights_norm"), false);
  EXPECT_FLOAT_EQ(static_cast<float>(t.require_float("deepseek.expert_weights_scale")), 1.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(t.require_float("deepseek.rope.freq_base")), 10000.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(t.require_float("deepseek.attention.layer_norm_rms_epsilon")), 1e-6f);
  EXPECT_EQ(t.require_string("navee.prompt_template"), "deepseek-vl2");
  EXPECT_EQ(t.find("deepseek.attention.kv_lora_rank"), nullptr);
  // 3 + 4 layers x (2 norms + q k v o) + 3 dense + 3 MoE layers x (router + 3 stacked + 3 shared)
  EXPECT_EQ(t.tensors().size(), 3u + 4u * 6u + 3u + 3u * 7u);
  EXPECT_EQ(t.require_tensor("token_embd.weight").shape_string(), "[128, 768]");
  EXPECT_EQ(t.require_tensor("blk.1.ffn_gate_exps.weight").shape_string(), "[128, 32, 8]");
  EXPECT_EQ(t.require_tensor("blk.1.ffn_down_exps.weight").shape_string(), "[32, 128, 8]");
  EXPECT_EQ(t.require_tensor("blk.2.ffn_up_shexp.weight").shape_string(), "[128, 64]");
  EXPECT_EQ(t.require_tensor("blk.3.ffn_gate_inp.weight").type, DType::F32);
  EXPECT_EQ(t.require_tensor("blk.0.ffn_down.weight").shape_string(), "[320, 128]");
  EXPECT_EQ(t.find_tensor("blk.1.ffn_gate.weight"), nullptr);

  const auto st = SafetensorsModel::open(test::shared_path(kFixtures + "tiny-dsvl2-mha"));
  // q/k rows permuted for interleaved rope: GGUF row h*32 + 2i + s = HF row h*32 + s*16 + i.
  const auto q_hf = st.require("language.model.layers.2.self_attn.q_proj.weight").to_f32();
  const auto q = gguf_values(t, "blk.2.attn_q.weight");
  for (int h : {0, 3})
    for (int i : {0, 5, 15})
      for (int s : {0, 1})
        for (int col : {0, 77, 127})
          EXPECT_EQ(q[static_cast<size_t>((h * 32 + 2 * i + s) * 128 + col)],
                    q_hf[static_cast<size_t>((h * 32 + s * 16 + i) * 128 + col)]);
  const auto k_hf = st.require("language.model.layers.0.self_attn.k_proj.weight").to_f32();
  const auto k = gguf_values(t, "blk.0.attn_k.weight");
  EXPECT_EQ(k[static_cast<size_t>(1 * 128 + 9)], k_hf[static_cast<size_t>(16 * 128 + 9)]);  // row 1 = HF row 16
  EXPECT_EQ(gguf_values(t, "blk.0.attn_v.weight"), st.require("language.model.layers.0.self_attn.v_proj.weight").to_f32());
  // Experts stacked expert-major: expert e's [32, 128] block at e * 32 * 128.
  const auto up = gguf_values(t, "blk.3.ffn_up_exps.weight");
  const auto up5 = st.require("language.model.layers.3.mlp.experts.5.up_proj.weight").to_f32();
  EXPECT_EQ(std::vector<float>(up.begin() + 5 * 32 * 128, up.begin() + 6 * 32 * 128), up5);
  EXPECT_EQ(gguf_values(t, "output.weight"), st.require("language.lm_head.weight").to_f32());

  // The tokenizer in the file is the one navee tokenize uses.
  const Tokenizer tok = Tokenizer::from_gguf(t);
  EXPECT_EQ(tok.n_vocab(), 768);
  const auto ids = tok.encode("<|User|>: hi");
  ASSERT_GE(ids.size(), 4u);
  EXPECT_EQ(ids[0], 0);    // BOS, as tokenizer_config.json's add_bos_token says
  EXPECT_EQ(ids[1], 748);  // <|User|>, matched whole
  EXPECT_EQ(ids[2], 61);   // ':'
}

TEST(ConvertDeepseekVl2, MlaCheckpointBecomesLlamaCppDeepseek2) {
  NAVEE_REQUIRE_SHARED(kFixtures + "tiny-dsvl2-mla/model.safetensors");
  const auto c = convert_fixture("tiny-dsvl2-mla", DType::F32);
  const gguf::Reader& t = *c->text;
  EXPECT_EQ(t.require_string("general.architecture"), "deepseek2");
  EXPECT_EQ(t.require_int("deepseek2.attention.head_count_kv"), 1);
  EXPECT_EQ(t.require_int("deepseek2.attention.kv_lora_rank"), 64);
  EXPECT_EQ(t.require_int("deepseek2.attention.key_length"), 64 + 16);
  EXPECT_EQ(t.require_int("deepseek2.attention.value_length"), 64);
  EXPECT_EQ(t.require_int("deepseek2.attention.key_length_mla"), 48);
  EXPECT_EQ(t.require_int("deepseek2.attention.value_length_mla"), 32);
  EXPECT_EQ(t.require_int("deepseek2.rope.dimension_count"), 16);
  EXPECT_EQ(t.find("deepseek2.attention.q_lora_rank"), nullptr);  // q_lora_rank: null
  EXPECT_EQ(t.require_tensor("blk.0.attn_q.weight").shape_string(), "[128, 192]");
  EXPECT_EQ(t.require_tensor("blk.0.attn_kv_a_mqa.weight").shape_string(), "[128, 80]");
  EXPECT_EQ(t.require_tensor("blk.0.attn_kv_a_norm.weight").shape_string(), "[64]");
  EXPECT_EQ(t.require_tensor("blk.0.attn_k_b.weight").shape_string(), "[32, 64, 4]");
  EXPECT_EQ(t.require_tensor("blk.0.attn_v_b.weight").shape_string(), "[64, 32, 4]");
  EXPECT_EQ(t.require_tensor("blk.0.attn_output.weight").shape_string(), "[128, 128]");
  EXPECT_EQ(t.find_tensor("blk.0.attn_kv_b.weight"), nullptr);

  const auto st = SafetensorsModel::open(test::shared_path(kFixtures + "tiny-dsvl2-mla"));
  // kv_b_proj [4 * (32 + 32), 64]: k_b[h][x][j] = kv_b[h*64 + j][x]; v_b[h][i][x] = kv_b[h*64 + 32 + i][x].
  const auto kvb = st.require("language.model.layers.1.self_attn.kv_b_proj.weight").to_f32();
  const auto kb = gguf_values(t, "blk.1.attn_k_b.weight");
  const auto vb = gguf_values(t, "blk.1.attn_v_b.weight");
  for (int h : {0, 2, 3})
    for (int x : {0, 13, 63})
      for (int j : {0, 7, 31}) {
        EXPECT_EQ(kb[static_cast<size_t>((h * 64 + x) * 32 + j)], kvb[static_cast<size_t>((h * 64 + j) * 64 + x)]);
        EXPECT_EQ(vb[static_cast<size_t>((h * 32 + j) * 64 + x)], kvb[static_cast<size_t>((h * 64 + 32 + j) * 64 + x)]);
      }
  // MLA's q is not permuted (the reference's rope is the interleaved one already).
  EXPECT_EQ(gguf_values(t, "blk.1.attn_q.weight"), st.require("language.model.layers.1.self_attn.q_proj.weight").to_f32());
}

TEST(ConvertDeepseekVl2, MmprojHoldsTowerProjectorAndLayoutVectors) {
  NAVEE_REQUIRE_SHARED(kFixtures + "tiny-dsvl2-mha/model.safetensors");
  const auto c = convert_fixture("tiny-dsvl2-mha", DType::F32);
  const gguf::Reader& m = *c->mmproj;
  EXPECT_EQ(m.require_string("general.architecture"), "clip");
  EXPECT_EQ(m.require_string("clip.projector_type"), "deepseek-vl2");
  EXPECT_EQ(m.require_int("clip.vision.image_size"), 384);
  EXPECT_EQ(m.require_int("clip.vision.patch_size"), 14);
  EXPECT_EQ(m.require_int("clip.vision.embedding_length"), 64);
  EXPECT_EQ(m.require_int("clip.vision.feed_forward_length"), 239);
  EXPECT_EQ(m.require_int("clip.vision.block_count"), 2);
  EXPECT_EQ(m.require_int("clip.vision.attention.head_count"), 4);
  EXPECT_EQ(m.require_int("clip.vision.projection_dim"), 128);
  EXPECT_EQ(m.require_int("clip.vision.deepseek_vl2.downsample_ratio"), 2);
  const auto& res = m.require_array("clip.vision.deepseek_vl2.candidate_resolutions");
  ASSERT_EQ(res.items.size(), 46u);
  EXPECT_EQ(res.items[2].as_int(), 384);   // [384, 768]: width first
  EXPECT_EQ(res.items[3].as_int(), 768);
  EXPECT_EQ(m.require_array("clip.vision.deepseek_vl2.pad_color").items[0].as_int(), 127);
  EXPECT_FLOAT_EQ(static_cast<float>(*m.require_array("clip.vision.image_mean").items[1].as_float()), 0.5f);
  // 3 embeddings + 2 blocks x 16 + 2 post_ln + 4 projector + 2 layout vectors; attn_pool dropped
  EXPECT_EQ(m.tensors().size(), 3u + 2u * 16u + 2u + 4u + 2u);
  EXPECT_EQ(m.require_tensor("v.patch_embd.weight").shape_string(), "[14, 14, 3, 64]");
  EXPECT_EQ(m.require_tensor("v.position_embd.weight").shape_string(), "[64, 729]");
  EXPECT_EQ(m.require_tensor("v.blk.1.ffn_up.weight").shape_string(), "[64, 239]");
  EXPECT_EQ(m.require_tensor("mm.0.weight").shape_string(), "[256, 128]");
  EXPECT_EQ(m.require_tensor("v.view_seperator").shape_string(), "[128]");

  const auto st = SafetensorsModel::open(test::shared_path(kFixtures + "tiny-dsvl2-mha"));
  const auto qkv = st.require("vision.blocks.1.attn.qkv.weight").to_f32();
  const auto kw = gguf_values(m, "v.blk.1.attn_k.weight");
  EXPECT_EQ(kw, std::vector<float>(qkv.begin() + 64 * 64, qkv.begin() + 2 * 64 * 64));
  const auto qkv_b = st.require("vision.blocks.1.attn.qkv.bias").to_f32();
  EXPECT_EQ(gguf_values(m, "v.blk.1.attn_v.bias"), std::vector<float>(qkv_b.begin() + 128, qkv_b.end()));
  EXPECT_EQ(gguf_values(m, "v.position_embd.weight"), st.require("vision.pos_embed").to_f32());
  EXPECT_EQ(gguf_values(m, "v.image_newline"), st.require("image_newline").to_f32());
}

TEST(ConvertDeepseekVl2, ShardedFolderConvertsToTheSameBytes) {
  NAVEE_REQUIRE_SHARED(kFixtures + "tiny-dsvl2-mla/model.safetensors");
  const auto src = test::shared_path(kFixtures + "tiny-dsvl2-mla");
  test::TempDir tmp;
  const auto single = tmp / "a" / "tiny-dsvl2-mla";
  const auto sharded = tmp / "b" / "tiny-dsvl2-mla";
  for (const auto& d : {single, sharded}) {
    std::filesystem::create_directories(d);
    for (const char* f : {"config.json", "processor_config.json", "tokenizer.json", "tokenizer_config.json",
                          "special_tokens_map.json"})
      std::filesystem::copy_file(src / f, d / f);
  }
  std::filesystem::copy_file(src / "model.safetensors", single / "model.safetensors");
  // Two shards: the language model in one, everything else in the other, with the index HF writes.
  const auto whole = SafetensorsFile::open(src / "model.safetensors");
  std::vector<test::StEntry> part[2];
  nlohmann::json weight_map = nlohmann::json::object();
  const char* names[2] = {"model-00001-of-00002.safetensors", "model-00002-of-00002.safetensors"};
  for (const StTensor& t : whole->tensors()) {
    const int k = t.name.rfind("language.", 0) == 0 ? 0 : 1;
    part[k].push_back({t.name, std::string(st_dtype_name(t.dtype)), t.shape,
                       std::vector<uint8_t>(reinterpret_cast<const uint8_t*>(t.data.data()),
                                            reinterpret_cast<const uint8_t*>(t.data.data()) + t.data.size())});
    weight_map[t.name] = names[k];
  }
  for (int k = 0; k < 2; ++k) test::write_bytes(sharded / names[k], test::st_build(part[k]));
  test::write_text(sharded / "model.safetensors.index.json",
                   nlohmann::json{{"metadata", {{"total_size", 0}}}, {"weight_map", weight_map}}.dump());
  ASSERT_TRUE(SafetensorsModel::open(sharded).sharded());

  for (const auto& d : {single, sharded}) {
    ConvertOptions o;
    o.hf_dir = d;
    o.text_out = d / "text.gguf";
    o.mmproj_out = d / "mmproj.gguf";
    convert_deepseek_vl2(o);
  }
  for (const char* f : {"text.gguf", "mmproj.gguf"})
    EXPECT_TRUE(test::read_text_file(single / f) == test::read_text_file(sharded / f)) << f << " differs";
}

class BadConfig : public ::testing::Test {
 protected:
  void SetUp() override {
    NAVEE_REQUIRE_SHARED(kFixtures + "tiny-dsvl2-mla/config.json");
    good = nlohmann::json::parse(test::read_text_file(test::shared_path(kFixtures + "tiny-dsvl2-mla/config.json")));
  }
  std::string error_with(const nlohmann::json& j) {
    test::write_text(dir / "config.json", j.dump());
    return test::error_of([&] { DeepseekVl2Config::from_dir(dir.path()); });
  }
  test::TempDir dir;
  nlohmann::json good;
};

TEST_F(BadConfig, NamesTheFieldAtFault) {
  EXPECT_EQ(error_with(good), "");
  auto j = good;
  j["model_type"] = "llava";
  EXPECT_NE(error_with(j).find("model_type is 'llava', expected 'deepseek_vl_v2'"), std::string::npos);
  j = good;
  j["language_config"]["hidden_size"] = "wide";
  EXPECT_NE(error_with(j).find("config.json: language_config.hidden_size is \"wide\", expected an integer"),
            std::string::npos)
      << error_with(j);
  j = good;
  j["language_config"]["num_experts_per_tok"] = 9;
  EXPECT_NE(error_with(j).find("num_experts_per_tok is 9, more than n_routed_experts 8"), std::string::npos);
  j = good;
  j["language_config"].erase("topk_method");
  EXPECT_NE(error_with(j).find("'gready' (the reference's default"), std::string::npos) << error_with(j);
  j = good;
  j["language_config"]["rope_scaling"] = {{"type", "yarn"}};
  EXPECT_NE(error_with(j).find("language_config.rope_scaling: rope scaling (YaRN) is not supported"), std::string::npos);
  j = good;
  j["language_config"]["scoring_func"] = "relu";
  EXPECT_NE(error_with(j).find("scoring_func is 'relu'"), std::string::npos);
  j = good;
  j["vision_config"].erase("width");
  EXPECT_NE(error_with(j).find("vision_config.width is missing"), std::string::npos);
  j = good;
  j["projector_config"]["projector_type"] = "linear";
  EXPECT_NE(error_with(j).find("projector_config.projector_type is 'linear'"), std::string::npos);
  j = good;
  j["tile_tag"] = "1D";
  EXPECT_NE(error_with(j).find("tile_tag is '1D'"), std::string::npos);
  j = good;
  j["candidate_resolutions"][2] = {384};
  EXPECT_NE(error_with(j).find("candidate_resolutions entry 2"), std::string::npos);
  j = good;
  j.erase("language_config");
  EXPECT_NE(error_with(j).find("language_config is missing"), std::string::npos);
  test::write_text(dir / "config.json", "{");
  EXPECT_NE(test::error_of([&] { DeepseekVl2Config::from_dir(dir.path()); }).find("not valid JSON"), std::string::npos);
}

TEST_F(BadConfig, SmallStyleConfigGetsTheReferenceDefaults) {
  // VL2-Small's config leaves out vocab_size, the MLA dims, bos/eos, use_mla and projector n_embed.
  auto j = good;
  for (const char* k : {"vocab_size", "kv_lora_rank", "qk_nope_head_dim", "qk_rope_head_dim", "v_head_dim",
                        "bos_token_id", "eos_token_id"})
    j["language_config"].erase(k);
  j["projector_config"].erase("n_embed");
  j["projector_config"].erase("input_dim");
  test::write_text(dir / "config.json", j.dump());
  const auto c = DeepseekVl2Config::from_dir(dir.path());
  EXPECT_TRUE(c.text.use_mla);
  EXPECT_EQ(c.text.vocab_size, 102400);
  EXPECT_EQ(c.text.kv_lora_rank, 512);
  EXPECT_EQ(c.text.qk_nope_head_dim, 128);
  EXPECT_EQ(c.text.qk_rope_head_dim, 64);
  EXPECT_EQ(c.text.v_head_dim, 128);
  EXPECT_EQ(c.text.bos_token_id, 100000);
  EXPECT_FALSE(c.text.q_lora_rank.has_value());  // stated as null
  EXPECT_EQ(c.projector.n_embed, 2048);
  EXPECT_EQ(c.projector.input_dim, 1152);
  EXPECT_EQ(c.candidate_resolutions.size(), 23u);
}

TEST(ConvertDeepseekVl2, RefusesACheckpointThatDoesNotFitTheConfig) {
  NAVEE_REQUIRE_SHARED(kFixtures + "tiny-dsvl2-mha/config.json");
  test::TempDir tmp;
  const auto src = test::shared_path(kFixtures + "tiny-dsvl2-mha");
  for (const char* f : {"config.json", "tokenizer.json", "tokenizer_config.json"})
    std::filesystem::copy_file(src / f, tmp / f);
  // The MLA checkpoint's weights under the MHA config: the first attention tensor is missing.
  std::filesystem::copy_file(test::shared_path(kFixtures + "tiny-dsvl2-mla/model.safetensors"), tmp / "model.safetensors");
  ConvertOptions o;
  o.hf_dir = tmp.path();
  o.text_out = tmp / "t.gguf";
  const std::string e = test::error_of([&] { convert_deepseek_vl2(o); });
  EXPECT_NE(e.find("tensor 'language.model.layers.0.self_attn.q_proj.weight' has shape [192, 128], expected [128, 128]"),
            std::string::npos)
      << e;
  EXPECT_FALSE(std::filesystem::exists(tmp / "t.gguf"));
}

}  // namespace
}  // namespace navee::hf
