// safetensors reader: well-formed files (values, dtypes, metadata, zero-size tensors), every class of
// malformed header with the words of its error, sharded folders and their index checks.

#include "hf/safetensors_builder.hpp"
#include "support/error_text.hpp"
#include "support/shared_data.hpp"
#include "support/temp_dir.hpp"

#include <navee/core/error.hpp>
#include <navee/hf/safetensors.hpp>

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace navee::hf {
namespace {

using test::error_of;
using test::st_build;
using test::st_image;

std::string st_error(const std::vector<std::byte>& bytes) {
  return error_of([&] { SafetensorsFile::from_bytes(bytes, "t.safetensors"); });
}

TEST(Safetensors, ReadsTensorsOfEachDtype) {
  std::vector<uint8_t> f16 = {0x00, 0x3c, 0x00, 0xc0};  // 1.0, -2.0
  const auto bytes = st_build({{"a", "BF16", {2, 3}, test::bf16_bytes({1, 2, 3, -4, 0.5f, 1e-3f})},
                               {"b", "F32", {2}, test::f32_bytes({3.25f, -7})},
                               {"c", "F16", {2}, f16},
                               {"empty", "F32", {0, 4}, {}}},
                              {{"format", "pt"}});
  const auto f = SafetensorsFile::from_bytes(bytes, "t.safetensors");
  ASSERT_EQ(f->tensors().size(), 4u);
  const StTensor* a = f->find("a");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->dtype, StDType::BF16);
  EXPECT_EQ(a->shape_string(), "[2, 3]");
  EXPECT_EQ(a->n_elements(), 6);
  const auto av = a->to_f32();
  EXPECT_EQ(av[0], 1.0f);
  EXPECT_EQ(av[3], -4.0f);
  EXPECT_EQ(av[5], bf16_to_f32(f32_to_bf16(1e-3f)));
  EXPECT_EQ(f->find("b")->to_f32(), (std::vector<float>{3.25f, -7.0f}));
  EXPECT_EQ(f->find("c")->to_f32(), (std::vector<float>{1.0f, -2.0f}));
  EXPECT_EQ(f->find("empty")->n_elements(), 0);
  EXPECT_EQ(f->find("missing"), nullptr);
  EXPECT_EQ(f->metadata().at("format"), "pt");
}

TEST(Safetensors, AcceptsHeaderPaddingAndAnyTensorOrder) {
  // Offsets need not follow the header's key order; the header may be padded with spaces (writers align
  // the data buffer to 8 bytes that way).
  const std::string header =
      R"({"z":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}}   )";
  const auto bytes = st_image(header, test::f32_bytes({1, 2}));  // from_bytes reads them in place: keep them
  const auto f = SafetensorsFile::from_bytes(bytes, "t.safetensors");
  EXPECT_EQ(f->find("z")->to_f32()[0], 1.0f);
  EXPECT_EQ(f->find("a")->to_f32()[0], 2.0f);
}

TEST(Safetensors, RefusesMalformedFramingWithClearErrors) {
  EXPECT_NE(st_error({}).find("too short"), std::string::npos);
  auto huge = st_image("{}", {});
  huge[5] = std::byte{0x7f};  // header length far beyond the file
  EXPECT_NE(st_error(huge).find("above the safetensors limit"), std::string::npos);
  auto past = st_image("{}", {});
  past[0] = std::byte{50};
  EXPECT_NE(st_error(past).find("runs past the end of the file"), std::string::npos);
  EXPECT_NE(st_error(st_image("[1,2]", {})).find("does not start with '{'"), std::string::npos);
  EXPECT_NE(st_error(st_image("{\"a\":", {})).find("not valid JSON"), std::string::npos);
  EXPECT_NE(st_error(st_image("{\"a\":\"\xff\"}", {})).find("not valid JSON"), std::string::npos);  // not UTF-8
}

TEST(Safetensors, RefusesBadTensorEntries) {
  const auto one = [](const std::string& entry, size_t data_bytes) {
    return st_error(st_image("{\"w\":" + entry + "}", std::vector<uint8_t>(data_bytes)));
  };
  EXPECT_NE(one("3", 0).find("tensor 'w' is a JSON number"), std::string::npos);
  EXPECT_NE(one(R"({"shape":[1],"data_offsets":[0,4]})", 4).find("no 'dtype'"), std::string::npos);
  const std::string i64 = one(R"({"dtype":"I64","shape":[1],"data_offsets":[0,8]})", 8);
  EXPECT_NE(i64.find("tensor 'w' has dtype 'I64'"), std::string::npos) << i64;
  EXPECT_NE(i64.find("BF16, F16 and F32"), std::string::npos);
  EXPECT_NE(one(R"({"dtype":"F32","data_offsets":[0,4]})", 4).find("no 'shape'"), std::string::npos);
  EXPECT_NE(one(R"({"dtype":"F32","shape":[-1],"data_offsets":[0,4]})", 4).find("not a non-negative integer"),
            std::string::npos);
  EXPECT_NE(one(R"({"dtype":"F32","shape":[1.5],"data_offsets":[0,4]})", 4).find("not a non-negative integer"),
            std::string::npos);
  EXPECT_NE(one(R"({"dtype":"F32","shape":[1,1,1,1,1,1,1,1,1],"data_offsets":[0,4]})", 4).find("9 dimensions"),
            std::string::npos);
  EXPECT_NE(one(R"({"dtype":"F32","shape":[4294967296,4294967296],"data_offsets":[0,4]})", 4).find("overflows"),
            std::string::npos);
  EXPECT_NE(one(R"({"dtype":"F32","shape":[1]})", 4).find("no 'data_offsets'"), std::string::npos);
  EXPECT_NE(one(R"({"dtype":"F32","shape":[1],"data_offsets":[0]})", 4).find("expected [begin, end]"),
            std::string::npos);
  EXPECT_NE(one(R"({"dtype":"F32","shape":[1],"data_offsets":[8,4]})", 8).find("is before begin"), std::string::npos);
  const std::string size = one(R"({"dtype":"F32","shape":[2],"data_offsets":[0,4]})", 4);
  EXPECT_NE(size.find("hold 4 bytes, but F32 [2] needs 8"), std::string::npos) << size;
  EXPECT_NE(one(R"({"dtype":"F32","shape":[2],"data_offsets":[0,8]})", 4).find("past the data buffer"),
            std::string::npos);
  EXPECT_NE(st_error(st_image(R"({"__metadata__":{"a":1}})", {})).find("expected a string"), std::string::npos);
}

TEST(Safetensors, RefusesGapsOverlapsTrailingBytesAndDuplicates) {
  const auto two = [](const std::string& a, const std::string& b, size_t data_bytes) {
    return st_error(st_image("{\"a\":" + a + ",\"b\":" + b + "}", std::vector<uint8_t>(data_bytes)));
  };
  const std::string f1 = R"({"dtype":"F32","shape":[1],"data_offsets":)";
  EXPECT_NE(two(f1 + "[0,4]}", f1 + "[8,12]}", 12).find("a gap after"), std::string::npos);
  EXPECT_NE(two(f1 + "[0,4]}", f1 + "[0,4]}", 4).find("overlapping"), std::string::npos);
  EXPECT_NE(two(f1 + "[4,8]}", f1 + "[8,12]}", 12).find("starts at data offset 4, expected 0"), std::string::npos);
  const std::string trailing = two(f1 + "[0,4]}", f1 + "[4,8]}", 9);
  EXPECT_NE(trailing.find("cover 8 bytes of the 9-byte data buffer"), std::string::npos) << trailing;
  const std::string dup = st_error(st_image("{\"a\":" + f1 + "[0,4]},\"a\":" + f1 + "[4,8]}}", std::vector<uint8_t>(8)));
  EXPECT_NE(dup.find("names 'a' twice"), std::string::npos) << dup;
}

TEST(Safetensors, ErrorsNameTheFile) {
  test::TempDir dir;
  const auto path = dir / "bad.safetensors";
  test::write_bytes(path, st_image("{\"w\":3}", {}));
  const std::string e = error_of([&] { SafetensorsFile::open(path); });
  EXPECT_NE(e.find(path.string()), std::string::npos) << e;
  EXPECT_NE(error_of([&] { SafetensorsFile::open(dir / "absent.safetensors"); }).find("absent.safetensors"),
            std::string::npos);
}

class ShardedFolder : public ::testing::Test {
 protected:
  void write_shards() {
    test::write_bytes(dir / "model-00001-of-00002.safetensors",
                      st_build({{"x", "F32", {2}, test::f32_bytes({1, 2})}, {"y", "BF16", {1}, test::bf16_bytes({3})}}));
    test::write_bytes(dir / "model-00002-of-00002.safetensors", st_build({{"z", "F32", {1}, test::f32_bytes({4})}}));
  }
  void write_index(const std::string& weight_map) {
    test::write_text(dir / "model.safetensors.index.json",
                     R"({"metadata":{"total_size":16},"weight_map":)" + weight_map + "}");
  }
  std::string open_error() {
    return error_of([&] { SafetensorsModel::open(dir.path()); });
  }
  test::TempDir dir;
  const std::string good_map =
      R"({"x":"model-00001-of-00002.safetensors","y":"model-00001-of-00002.safetensors","z":"model-00002-of-00002.safetensors"})";
};

TEST_F(ShardedFolder, OpensEveryShardThroughTheIndex) {
  write_shards();
  write_index(good_map);
  const auto m = SafetensorsModel::open(dir.path());
  EXPECT_TRUE(m.sharded());
  EXPECT_EQ(m.files().size(), 2u);
  ASSERT_EQ(m.tensors().size(), 3u);
  EXPECT_EQ(m.tensors()[0]->name, "x");
  EXPECT_EQ(m.require("z").to_f32()[0], 4.0f);
  EXPECT_EQ(m.require("y").to_f32()[0], 3.0f);
  EXPECT_NE(m.require("z").file->find("model-00002-of-00002"), std::string::npos);
  EXPECT_NE(error_of([&] { m.require("w"); }).find("tensor 'w' is missing"), std::string::npos);
}

TEST_F(ShardedFolder, RefusesAnIndexThatDisagreesWithItsShards) {
  write_shards();
  write_index(R"({"x":"model-00002-of-00002.safetensors","y":"model-00001-of-00002.safetensors","z":"model-00002-of-00002.safetensors"})");
  EXPECT_NE(open_error().find("places tensor 'x' in 'model-00002-of-00002.safetensors', which does not hold it"),
            std::string::npos)
      << open_error();
  write_index(R"({"x":"model-00001-of-00002.safetensors","z":"model-00002-of-00002.safetensors"})");
  EXPECT_NE(open_error().find("holds tensor 'y', which the weight_map does not list"), std::string::npos) << open_error();
  write_index(R"({"x":"model-00001-of-00002.safetensors","y":"model-00001-of-00002.safetensors","z":"missing.safetensors"})");
  EXPECT_NE(open_error().find("names shard 'missing.safetensors', which does not exist"), std::string::npos);
  write_index(R"({"x":"../model-00001-of-00002.safetensors"})");
  EXPECT_NE(open_error().find("is not a file name inside the folder"), std::string::npos);
  write_index(R"({"x":3})");
  EXPECT_NE(open_error().find("expected a shard file name"), std::string::npos);
  write_index("[]");
  EXPECT_NE(open_error().find("'weight_map' is missing or not an object"), std::string::npos);
  test::write_text(dir / "model.safetensors.index.json", "{not json");
  EXPECT_NE(open_error().find("not valid JSON"), std::string::npos);
}

TEST(SafetensorsModel, SingleFileAndMissingWeights) {
  test::TempDir dir;
  EXPECT_NE(error_of([&] { SafetensorsModel::open(dir.path()); }).find("no model.safetensors.index.json or model.safetensors"),
            std::string::npos);
  test::write_bytes(dir / "model.safetensors", st_build({{"w", "F32", {1}, test::f32_bytes({5})}}));
  const auto m = SafetensorsModel::open(dir.path());
  EXPECT_FALSE(m.sharded());
  EXPECT_EQ(m.require("w").to_f32()[0], 5.0f);
}

}  // namespace
}  // namespace navee::hf

namespace navee::hf {
namespace {

// The shared DeepSeek-VL2 fixture folders: real key names, BF16, one model.safetensors each.
TEST(SafetensorsFixture, OpensTheDeepseekVl2Folders) {
  NAVEE_REQUIRE_SHARED("fixtures/models/deepseek-vl2/tiny-dsvl2-mha/model.safetensors");
  for (const char* name : {"tiny-dsvl2-mha", "tiny-dsvl2-mla"}) {
    const auto m = SafetensorsModel::open(test::shared_path(std::string("fixtures/models/deepseek-vl2/") + name));
    EXPECT_FALSE(m.sharded());
    size_t vision_blocks = 0;
    for (const StTensor* t : m.tensors()) {
      EXPECT_EQ(t->dtype, StDType::BF16) << t->name;
      if (t->name.rfind("vision.blocks.", 0) == 0) ++vision_blocks;
    }
    EXPECT_EQ(vision_blocks, 2u * 12u) << name;  // 2 blocks x (2 norms, qkv, proj, fc1, fc2) x (weight, bias)
    EXPECT_EQ(m.require("vision.pos_embed").shape_string(), "[1, 729, 64]");
    EXPECT_EQ(m.require("vision.patch_embed.proj.weight").shape_string(), "[64, 3, 14, 14]");
    EXPECT_EQ(m.require("language.lm_head.weight").shape_string(), "[768, 128]");
    const auto nl = m.require("image_newline").to_f32();
    ASSERT_EQ(nl.size(), 128u);
    float sum_sq = 0;
    for (const float v : nl) sum_sq += v * v;
    EXPECT_GT(sum_sq, 0.0f);  // random weights, not a zero buffer read from the wrong offset
  }
}

}  // namespace
}  // namespace navee::hf
