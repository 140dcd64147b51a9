// Every fixture model in ../shared/fixtures/models reads, with the facts its README states.

#include "support/shared_data.hpp"

#include <navee/gguf/reader.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

namespace navee::gguf {
namespace {

std::filesystem::path models_dir() { return navee::test::shared_path("fixtures/models"); }

TEST(GgufFixtures, EveryFixtureReadsWithTensorsInsideTheFile) {
  NAVEE_REQUIRE_SHARED("fixtures/models");
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(models_dir())) {
    if (entry.path().extension() != ".gguf") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    const auto r = Reader::open(entry.path());
    EXPECT_EQ(r->version(), 3u);
    EXPECT_EQ(r->file_size(), std::filesystem::file_size(entry.path()));
    EXPECT_TRUE(r->get_string("general.architecture").has_value());
    ASSERT_FALSE(r->tensors().empty());
    std::set<uint64_t> offsets;
    for (const TensorInfo& t : r->tensors()) {
      const auto data = r->tensor_data(t);
      EXPECT_EQ(data.size(), t.nbytes) << t.name;
      EXPECT_EQ(t.nbytes, dtype_row_bytes(t.type, t.ne[0]) * static_cast<size_t>(t.rows())) << t.name;
      EXPECT_LE(r->data_offset() + t.offset + t.nbytes, r->file_size()) << t.name;
      EXPECT_TRUE(offsets.insert(t.offset).second) << t.name;
    }
  }
  EXPECT_GE(files, 19u);
}

TEST(GgufFixtures, TinyLlamaF32Facts) {
  NAVEE_REQUIRE_SHARED("fixtures/models/tiny-llama-f32.gguf");
  const auto r = Reader::open(models_dir() / "tiny-llama-f32.gguf");
  EXPECT_EQ(r->require_string("general.architecture"), "llama");
  EXPECT_EQ(r->require_int("llama.block_count"), 4);
  EXPECT_EQ(r->require_int("llama.embedding_length"), 256);
  EXPECT_EQ(r->require_int("llama.feed_forward_length"), 512);
  EXPECT_EQ(r->require_int("llama.attention.head_count"), 8);
  EXPECT_EQ(r->require_int("llama.attention.head_count_kv"), 2);
  EXPECT_EQ(r->require_float("llama.rope.freq_base"), 10000.0);
  const Array& tokens = r->require_array("tokenizer.ggml.tokens");
  EXPECT_EQ(tokens.element_type, ValueType::STRING);
  ASSERT_EQ(tokens.items.size(), 1024u);
  EXPECT_EQ(*tokens.items[1].as_string(), "<s>");
  EXPECT_EQ(r->get_bool("tokenizer.ggml.add_bos_token"), true);

  const TensorInfo& q = r->require_tensor("blk.0.attn_q.weight");
  EXPECT_EQ(q.ne, (std::vector<int64_t>{256, 256}));
  EXPECT_EQ(q.type, DType::F32);
  EXPECT_EQ(q.nbytes, 256u * 256u * 4u);
  const TensorInfo& k = r->require_tensor("blk.0.attn_k.weight");
  EXPECT_EQ(k.ne, (std::vector<int64_t>{256, 64}));  // GQA: 2 KV heads of 32
  EXPECT_EQ(r->tensors().size(), 39u);
  EXPECT_EQ(r->require_tensor("token_embd.weight").rows(), 1024);
}

TEST(GgufFixtures, QuantizedMixesHaveTheirTypes) {
  NAVEE_REQUIRE_SHARED("fixtures/models/tiny-llama-q4_k_m.gguf");
  const auto km = Reader::open(models_dir() / "tiny-llama-q4_k_m.gguf");
  EXPECT_EQ(km->require_tensor("output.weight").type, DType::Q6_K);
  EXPECT_EQ(km->require_tensor("blk.0.attn_q.weight").type, DType::Q4_K);
  EXPECT_EQ(km->require_tensor("blk.0.attn_norm.weight").type, DType::F32);
  const auto q40 = Reader::open(models_dir() / "tiny-llama-q4_0.gguf");
  EXPECT_EQ(q40->require_tensor("output.weight").type, DType::Q6_K);  // legacy types keep output in Q6_K
  EXPECT_EQ(q40->require_tensor("blk.3.ffn_down.weight").type, DType::Q4_0);
}

TEST(GgufFixtures, LlavaTextAndMmprojFacts) {
  NAVEE_REQUIRE_SHARED("fixtures/models/tiny-llava16-mmproj-f16.gguf");
  const auto text = Reader::open(models_dir() / "tiny-llava-text-f16.gguf");
  EXPECT_EQ(text->require_int("llama.block_count"), 8);
  EXPECT_EQ(text->require_array("tokenizer.ggml.tokens").items.size(), 32000u);
  EXPECT_EQ(text->require_array("tokenizer.ggml.scores").element_type, ValueType::FLOAT32);

  const auto mm = Reader::open(models_dir() / "tiny-llava16-mmproj-f16.gguf");
  EXPECT_EQ(mm->require_string("general.architecture"), "clip");
  EXPECT_EQ(mm->require_int("clip.vision.image_size"), 336);
  EXPECT_EQ(mm->require_string("clip.vision.mm_patch_merge_type"), "spatial_unpad");
  const Array& fl = mm->require_array("clip.vision.feature_layer");
  ASSERT_EQ(fl.items.size(), 1u);
  EXPECT_EQ(fl.items[0].as_int(), 3);
  EXPECT_EQ(mm->require_tensor("v.patch_embd.weight").ne, (std::vector<int64_t>{14, 14, 3, 64}));
  EXPECT_NE(mm->find_tensor("model.image_newline"), nullptr);

  const auto nofl = Reader::open(models_dir() / "tiny-llava16-mmproj-nofl-f16.gguf");
  EXPECT_EQ(nofl->find("clip.vision.feature_layer"), nullptr);
}

}  // namespace
}  // namespace navee::gguf
