// Malformed and hostile images: each must be refused with one navee::Error that names the file, the field
// and what was expected; none may crash, hang or allocate for counts the file cannot hold.

#include "gguf_test_support.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace navee::gguf {
namespace {

using test::ImageBuilder;
using test::read_error;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr uint32_t kF32 = 0;
constexpr uint32_t kQ8_0 = 8;

// One F32 tensor of `ne` at `offset`, followed by `data_bytes` bytes of data.
std::vector<std::byte> one_tensor(const std::vector<int64_t>& ne, uint32_t type, uint64_t offset, size_t data_bytes) {
  ImageBuilder b;
  b.header(3, 1, 0).tensor_info("blk.0.attn_q.weight", ne, type, offset).pad_to(32).zeros(data_bytes);
  return b.bytes;
}

TEST(GgufMalformed, EveryTruncationThrowsAndNeverCrashes) {
  const auto full = test::small_valid_image();
  const auto r = Reader::from_bytes(full, "full.gguf");
  uint64_t data_end = 0;  // the trailing padding after the last tensor is not needed
  for (const TensorInfo& t : r->tensors())
    data_end = std::max<uint64_t>(data_end, r->data_offset() + t.offset + t.nbytes);
  ASSERT_LT(data_end, full.size());
  for (size_t n = 0; n < full.size(); ++n) {
    const std::vector<std::byte> prefix(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    if (n < data_end) {
      EXPECT_THAT(read_error(prefix), StartsWith("test.gguf: ")) << "prefix " << n;
    } else {
      EXPECT_NO_THROW(Reader::from_bytes(prefix, "test.gguf")) << "prefix " << n;
    }
  }
}

TEST(GgufMalformed, TruncatedStringNamesKeyAndOffset) {
  ImageBuilder b;
  b.header(3, 0, 1).str("general.name").u32(8).u64(10).u8('a');
  EXPECT_THAT(read_error(b.bytes),
              AllOf(HasSubstr("test.gguf: metadata key 'general.name': string length 10 runs past the end"),
                    HasSubstr("at byte 48")));
}

TEST(GgufMalformed, TensorOffsetPastTheEnd) {
  EXPECT_THAT(read_error(one_tensor({4}, kF32, 64, 16)),
              AllOf(HasSubstr("tensor 'blk.0.attn_q.weight'"), HasSubstr("past the end of the file")));
  EXPECT_THAT(read_error(one_tensor({8}, kF32, 0, 16)),  // needs 32 bytes, has 16
              HasSubstr("data [0, 32) of the data section"));
}

TEST(GgufMalformed, MisalignedOffset) {
  EXPECT_THAT(read_error(one_tensor({4}, kF32, 4, 64)),
              HasSubstr("tensor 'blk.0.attn_q.weight': data offset 4 is not a multiple of the alignment 32"));
}

TEST(GgufMalformed, AbsurdDimensions) {
  EXPECT_THAT(read_error(one_tensor({int64_t{1} << 62}, kF32, 0, 64)),
              AllOf(HasSubstr("tensor 'blk.0.attn_q.weight'"), HasSubstr("does not fit")));
  EXPECT_THAT(read_error(one_tensor({int64_t{1} << 40, int64_t{1} << 20}, kF32, 0, 64)),
              HasSubstr("past the end of the file"));
}

TEST(GgufMalformed, ElementCountOverflow) {
  EXPECT_THAT(read_error(one_tensor({int64_t{1} << 32, int64_t{1} << 32}, kF32, 0, 64)),
              HasSubstr("tensor 'blk.0.attn_q.weight': ne[1] = 4294967296 makes the element count overflow int64"));
}

TEST(GgufMalformed, ZeroDimensionDoesNotHideOverflow) {
  EXPECT_THAT(read_error(one_tensor({0, int64_t{1} << 32, int64_t{1} << 32}, kF32, 0, 64)),
              HasSubstr("ne[2] = 4294967296 makes the element count overflow int64"));
  const auto bytes = one_tensor({0, int64_t{1} << 40, int64_t{1} << 20}, kF32, 0, 0);
  const auto r = Reader::from_bytes(bytes, "empty.gguf");
  EXPECT_EQ(r->tensors()[0].nbytes, 0u);
  EXPECT_EQ(r->tensors()[0].n_elements(), 0);
  EXPECT_EQ(r->tensors()[0].rows(), int64_t{1} << 60);
}

TEST(GgufMalformed, NegativeDimension) {
  EXPECT_THAT(read_error(one_tensor({4, -1}, kF32, 0, 64)), HasSubstr("ne[1] is -1, expected >= 0"));
}

TEST(GgufMalformed, UnknownTensorTypeId) {
  EXPECT_THAT(read_error(one_tensor({4}, 99, 0, 64)),
              HasSubstr("tensor 'blk.0.attn_q.weight': unknown type id 99"));
  EXPECT_THAT(read_error(one_tensor({4}, 4, 0, 64)), HasSubstr("unknown type id 4"));  // removed Q4_2
}

TEST(GgufMalformed, KnownButUnsupportedTypeIsReadSoItCanBeShown) {
  const auto bytes = one_tensor({256}, 16, 0, 66);  // one iq2_xxs block
  const auto r = Reader::from_bytes(bytes, "iq.gguf");
  EXPECT_EQ(static_cast<uint32_t>(r->tensors()[0].type), 16u);
  EXPECT_FALSE(dtype_info(r->tensors()[0].type).weight_supported);
}

TEST(GgufMalformed, RowNotAMultipleOfTheBlock) {
  EXPECT_THAT(read_error(one_tensor({33}, kQ8_0, 0, 64)),
              HasSubstr("ne[0] = 33 is not a multiple of 32, the block size of q8_0"));
}

TEST(GgufMalformed, BadMagic) {
  auto bytes = test::small_valid_image();
  bytes[0] = std::byte{'X'};
  EXPECT_THAT(read_error(bytes), AllOf(StartsWith("test.gguf: magic: not a GGUF file"), HasSubstr("'XGUF'")));
  EXPECT_THAT(read_error({}), AllOf(StartsWith("test.gguf: magic: "), HasSubstr("expected 4 bytes, found 0")));
}

TEST(GgufMalformed, BadVersions) {
  ImageBuilder v1;
  v1.header(1, 0, 0);
  EXPECT_THAT(read_error(v1.bytes), HasSubstr("test.gguf: version: GGUF version 1 is not supported"));
  ImageBuilder v4;
  v4.header(4, 0, 0);
  EXPECT_THAT(read_error(v4.bytes), HasSubstr("test.gguf: version: expected 2 or 3, found 4"));
  ImageBuilder be;
  be.header(0x03000000u, 0, 0);
  EXPECT_THAT(read_error(be.bytes), HasSubstr("found 3 byte-swapped: the file is big-endian"));
}

TEST(GgufMalformed, GiantStringLengthIsRefusedBeforeAllocation) {
  ImageBuilder b;
  b.header(3, 0, 1).u64(uint64_t{1} << 60).zeros(32);
  EXPECT_THAT(read_error(b.bytes),
              HasSubstr("metadata entry #0 key: string length 1152921504606846976 exceeds the limit"));
  ImageBuilder v;  // under the limit but past the end
  v.header(3, 0, 1).str("k").u32(8).u64(1000);
  ReadLimits limits;
  EXPECT_THAT(read_error(v.bytes, limits), HasSubstr("metadata key 'k': string length 1000 runs past the end"));
}

TEST(GgufMalformed, GiantArrayCountIsRefusedBeforeAllocation) {
  ImageBuilder b;
  b.header(3, 0, 1).str("tokenizer.ggml.tokens").u32(9).u32(8).u64(uint64_t{1} << 40).zeros(64);
  EXPECT_THAT(read_error(b.bytes),
              HasSubstr("metadata key 'tokenizer.ggml.tokens': array of 1099511627776 items exceeds the limit"));
  ImageBuilder c;  // under the item limit but more than the bytes left can hold
  c.header(3, 0, 1).str("tokenizer.ggml.tokens").u32(9).u32(8).u64(1000).zeros(64);
  EXPECT_THAT(read_error(c.bytes), HasSubstr("array of 1000 string items needs at least 8 bytes each"));
}

TEST(GgufMalformed, TotalArrayItemsAreBounded) {
  ImageBuilder b;
  b.header(3, 0, 2);
  b.str("first").u32(9).u32(0).u64(3).zeros(3);
  b.str("second").u32(9).u32(0).u64(3).zeros(3);
  ReadLimits limits;
  limits.max_total_array_items = 5;
  EXPECT_THAT(read_error(b.bytes, limits),
              HasSubstr("metadata key 'second': array of 3 items exceeds what is left (2) of the limit of 5"));
  limits.max_total_array_items = 6;
  EXPECT_NO_THROW(Reader::from_bytes(b.bytes, "ok.gguf", limits));
}

TEST(GgufMalformed, ArrayItemErrorNamesTheItem) {
  ImageBuilder b;
  b.header(3, 0, 1).str("tokenizer.ggml.tokens").u32(9).u32(8).u64(3).str("a").str("b").u64(99);
  EXPECT_THAT(read_error(b.bytes), HasSubstr("metadata key 'tokenizer.ggml.tokens' item 2: string length 99"));
}

TEST(GgufMalformed, AbsurdCountsAreRefusedBeforeAllocation) {
  ImageBuilder t;
  t.header(3, uint64_t{1} << 19, 0).zeros(100);
  EXPECT_THAT(read_error(t.bytes), HasSubstr("tensor count: 524288 tensors need at least 32 bytes each"));
  ImageBuilder big;
  big.header(3, ~uint64_t{0}, 0);
  EXPECT_THAT(read_error(big.bytes), HasSubstr("tensor count: 18446744073709551615 exceeds the limit"));
  ImageBuilder kv;
  kv.header(3, 0, 1000).zeros(100);
  EXPECT_THAT(read_error(kv.bytes), HasSubstr("metadata count: 1000 entries need at least 13 bytes each"));
}

TEST(GgufMalformed, DuplicateTensorNames) {
  ImageBuilder b;
  b.header(3, 2, 0).tensor_info("w", {4}, kF32, 0).tensor_info("w", {4}, kF32, 32).pad_to(32).zeros(64);
  EXPECT_THAT(read_error(b.bytes), HasSubstr("tensor 'w': duplicate tensor name (first defined as tensor #0)"));
}

TEST(GgufMalformed, OverlappingTensors) {
  ImageBuilder b;
  b.header(3, 2, 0).tensor_info("a", {16}, kF32, 0).tensor_info("b", {4}, kF32, 32).pad_to(32).zeros(128);
  EXPECT_THAT(read_error(b.bytes), HasSubstr("tensor 'b': data [32, 48) overlaps tensor 'a' at [0, 64)"));
}

TEST(GgufMalformed, DuplicateKeys) {
  ImageBuilder b;
  b.header(3, 0, 2).kv_u32("llama.block_count", 1).kv_u32("llama.block_count", 2);
  EXPECT_THAT(read_error(b.bytes),
              AllOf(HasSubstr("metadata key 'llama.block_count': duplicate key (first defined as entry #0)"),
                    HasSubstr("at byte 57")));
}

TEST(GgufMalformed, NamesInMessagesAreEscapedAndCut) {
  const std::string key = "k\x1b[2J" + std::string(200, 'a');
  ImageBuilder b;
  b.header(3, 0, 2).kv_u32(key, 1).kv_u32(key, 2);
  const std::string message = read_error(b.bytes);
  EXPECT_THAT(message, HasSubstr("metadata key 'k\\x1b[2Jaaa"));
  EXPECT_THAT(message, HasSubstr("... (205 bytes)': duplicate key"));
  EXPECT_LT(message.size(), 250u);
}

TEST(GgufMalformed, BadAlignment) {
  for (uint32_t a : {0u, 3u, 48u}) {
    ImageBuilder b;
    b.header(3, 0, 1).kv_u32("general.alignment", a);
    EXPECT_THAT(read_error(b.bytes),
                HasSubstr(fmt::format("metadata key 'general.alignment': value {}, expected a non-zero power of two",
                                      a)));
  }
  ImageBuilder wrong_type;
  wrong_type.header(3, 0, 1).str("general.alignment").u32(5).u32(32);
  EXPECT_THAT(read_error(wrong_type.bytes), HasSubstr("'general.alignment': type i32, expected u32"));
}

TEST(GgufMalformed, BadDimensionCount) {
  for (uint32_t n : {0u, 5u}) {
    ImageBuilder b;
    b.header(3, 1, 0).str("w").u32(n).zeros(64);
    EXPECT_THAT(read_error(b.bytes), HasSubstr(fmt::format("tensor 'w': n_dims is {}, expected 1..4", n)));
  }
}

TEST(GgufMalformed, BadNames) {
  ImageBuilder empty;
  empty.header(3, 1, 0).tensor_info("", {4}, kF32, 0).pad_to(32).zeros(16);
  EXPECT_THAT(read_error(empty.bytes), HasSubstr("tensor #0 name: empty name"));
  ImageBuilder longer;
  longer.header(3, 1, 0).tensor_info(std::string(64, 'n'), {4}, kF32, 0).pad_to(32).zeros(16);
  EXPECT_THAT(read_error(longer.bytes), HasSubstr("64 bytes, longer than ggml's limit of 63"));
}

TEST(GgufMalformed, UnknownValueTypeAndBadBool) {
  ImageBuilder t;
  t.header(3, 0, 1).str("k").u32(13).u32(0);
  EXPECT_THAT(read_error(t.bytes), HasSubstr("metadata key 'k': unknown value type 13, expected 0..12"));
  ImageBuilder b;
  b.header(3, 0, 1).str("k").u32(7).u8(2);
  EXPECT_THAT(read_error(b.bytes), HasSubstr("metadata key 'k': bool value 2, expected 0 or 1"));
}

TEST(GgufMalformed, ArraysNestedTooDeep) {
  ImageBuilder b;
  b.header(3, 0, 1).str("deep").u32(9);
  for (int i = 0; i < 3; ++i) b.u32(9).u64(1);
  b.u32(0).u64(0);
  ReadLimits limits;
  limits.max_array_depth = 3;
  EXPECT_THAT(read_error(b.bytes, limits),
              HasSubstr("metadata key 'deep' item 0 item 0 item 0: arrays nested 4 deep, more than the limit of 3"));
  limits.max_array_depth = 4;
  EXPECT_NO_THROW(Reader::from_bytes(b.bytes, "deep.gguf", limits));
}

TEST(GgufMalformed, DataSectionPastTheEnd) {
  ImageBuilder b;
  b.header(3, 1, 0).tensor_info("w", {0}, kF32, 0);  // no padding, nothing after the infos
  EXPECT_THAT(read_error(b.bytes), HasSubstr("data section: starts at byte"));
}

TEST(GgufLookups, TypedGettersNameKeyAndExpectedType) {
  const auto bytes = test::small_valid_image();
  const auto r = Reader::from_bytes(bytes, "m.gguf");
  EXPECT_EQ(r->get_int("absent"), std::nullopt);
  EXPECT_EQ(r->get_array("absent"), nullptr);
  const auto message = [](auto&& f) {
    try {
      f();
    } catch (const navee::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message([&] { (void)r->get_int("general.architecture"); }),
            "m.gguf: metadata key 'general.architecture': type string, expected an integer");
  EXPECT_EQ(message([&] { (void)r->require_string("general.name"); }),
            "m.gguf: metadata key 'general.name' is missing (expected string)");
  EXPECT_EQ(message([&] { (void)r->get_string("llama.block_count"); }),
            "m.gguf: metadata key 'llama.block_count': type u32, expected string");
  EXPECT_THAT(message([&] { (void)r->require_tensor("output.weight"); }),
              HasSubstr("m.gguf: tensor 'output.weight' not found"));
  EXPECT_EQ(r->require_float("llama.rope.freq_base"), 10000.0);
  EXPECT_EQ(r->require_array("tokenizer.ggml.tokens").items.size(), 2u);
}

}  // namespace
}  // namespace navee::gguf
