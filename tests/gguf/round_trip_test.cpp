// Writer -> reader round trips: every value type, nested and string arrays, alignments, version 2 images,
// files on disk.

#include "gguf_test_support.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <limits>
#include <unistd.h>

namespace navee::gguf {
namespace {

using test::as_bytes;
using test::ImageBuilder;
using ::testing::HasSubstr;

Value str(const char* s) { return Value{std::string(s)}; }

TEST(GgufRoundTrip, EveryScalarTypeKeepsTypeAndValue) {
  Writer w;
  w.set("u8", Value{uint8_t{200}});
  w.set("i8", Value{int8_t{-100}});
  w.set("u16", Value{uint16_t{60000}});
  w.set("i16", Value{int16_t{-30000}});
  w.set("u32", Value{uint32_t{4000000000u}});
  w.set("i32", Value{int32_t{-2000000000}});
  w.set("f32", Value{1.5f});
  w.set("bool", Value{true});
  w.set("string", str("h\xc3\xa9llo"));
  w.set("u64", Value{std::numeric_limits<uint64_t>::max()});
  w.set("i64", Value{std::numeric_limits<int64_t>::min()});
  w.set("f64", Value{-2.25e300});
  const auto bytes = w.to_bytes();
  const auto r = Reader::from_bytes(bytes, "mem.gguf");

  ASSERT_EQ(r->metadata().size(), 12u);
  const char* order[] = {"u8", "i8", "u16", "i16", "u32", "i32", "f32", "bool", "string", "u64", "i64", "f64"};
  for (size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(r->metadata()[i].first, order[i]);
    EXPECT_EQ(static_cast<size_t>(r->metadata()[i].second.type()), i <= 8 ? i : i + 1);  // ARRAY (9) is skipped
  }
  EXPECT_EQ(r->get_int("u8"), 200);
  EXPECT_EQ(r->get_int("i8"), -100);
  EXPECT_EQ(r->get_int("u16"), 60000);
  EXPECT_EQ(r->get_int("i16"), -30000);
  EXPECT_EQ(r->get_int("u32"), 4000000000);
  EXPECT_EQ(r->get_int("i32"), -2000000000);
  EXPECT_EQ(r->get_float("f32"), 1.5);
  EXPECT_EQ(r->get_bool("bool"), true);
  EXPECT_EQ(r->get_string("string"), "h\xc3\xa9llo");
  EXPECT_EQ(std::get<uint64_t>(r->find("u64")->data), std::numeric_limits<uint64_t>::max());
  EXPECT_EQ(r->get_int("i64"), std::numeric_limits<int64_t>::min());
  EXPECT_EQ(r->get_float("f64"), -2.25e300);
  EXPECT_EQ(r->version(), 3u);
  EXPECT_TRUE(r->tensors().empty());
}

TEST(GgufRoundTrip, ArraysOfEveryKindIncludingStringsAndNestedArrays) {
  Writer w;
  w.set("strings", Value{Array{ValueType::STRING, {str("<unk>"), str(""), str("\xe2\x96\x81the")}}});
  w.set("floats", Value{Array{ValueType::FLOAT32, {Value{0.5f}, Value{-1.0f}}}});
  w.set("empty", Value{Array{ValueType::INT32, {}}});
  Array inner1{ValueType::UINT8, {Value{uint8_t{1}}, Value{uint8_t{2}}}};
  Array inner2{ValueType::STRING, {str("x")}};
  Array deeper{ValueType::ARRAY, {Value{Array{ValueType::BOOL, {Value{false}, Value{true}}}}}};
  w.set("nested", Value{Array{ValueType::ARRAY, {Value{inner1}, Value{inner2}, Value{deeper}}}});
  const auto bytes = w.to_bytes();
  const auto r = Reader::from_bytes(bytes, "mem.gguf");

  const Array& s = r->require_array("strings");
  ASSERT_EQ(s.element_type, ValueType::STRING);
  ASSERT_EQ(s.items.size(), 3u);
  EXPECT_EQ(*s.items[0].as_string(), "<unk>");
  EXPECT_EQ(*s.items[1].as_string(), "");
  EXPECT_EQ(*s.items[2].as_string(), "\xe2\x96\x81the");

  const Array& f = r->require_array("floats");
  ASSERT_EQ(f.items.size(), 2u);
  EXPECT_EQ(f.items[1].as_float(), -1.0);

  EXPECT_EQ(r->require_array("empty").element_type, ValueType::INT32);
  EXPECT_TRUE(r->require_array("empty").items.empty());

  const Array& n = r->require_array("nested");
  ASSERT_EQ(n.element_type, ValueType::ARRAY);
  ASSERT_EQ(n.items.size(), 3u);
  EXPECT_EQ(n.items[0].as_array()->items[1].as_int(), 2);
  EXPECT_EQ(*n.items[1].as_array()->items[0].as_string(), "x");
  const Array* d = n.items[2].as_array()->items[0].as_array();
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->element_type, ValueType::BOOL);
  EXPECT_EQ(d->items[1].as_bool(), true);
}

TEST(GgufRoundTrip, TensorsKeepShapeTypeAndBytes) {
  const auto bytes = test::small_valid_image();
  const auto r = Reader::from_bytes(bytes, "mem.gguf");
  ASSERT_EQ(r->tensors().size(), 2u);
  const TensorInfo& a = r->require_tensor("a.weight");
  EXPECT_EQ(a.ne, (std::vector<int64_t>{4, 2}));
  EXPECT_EQ(a.type, DType::F32);
  EXPECT_EQ(a.n_elements(), 8);
  EXPECT_EQ(a.rows(), 2);
  EXPECT_EQ(a.shape_string(), "[4, 2]");
  EXPECT_EQ(a.nbytes, 32u);
  const auto data = r->tensor_data(a);
  ASSERT_EQ(data.size(), 32u);
  // The span points into the image itself (no copy), inside the data section.
  EXPECT_EQ(data.data(), bytes.data() + r->data_offset() + a.offset);
  EXPECT_LE(data.data() + data.size(), bytes.data() + bytes.size());
  float third = 0;
  std::memcpy(&third, data.data() + 8, 4);
  EXPECT_EQ(third, 3.0f);

  const TensorInfo& b = r->require_tensor("b.weight");
  EXPECT_EQ(b.type, DType::Q8_0);
  EXPECT_EQ(b.nbytes, 34u);
  EXPECT_EQ(b.offset % r->alignment(), 0u);
  for (std::byte x : r->tensor_data(b)) EXPECT_EQ(x, std::byte{0x11});
  EXPECT_EQ(r->find_tensor("missing"), nullptr);
}

class GgufAlignment : public ::testing::TestWithParam<uint32_t> {};

TEST_P(GgufAlignment, OffsetsAndDataStartFollowGeneralAlignment) {
  const uint32_t alignment = GetParam();
  Writer w;
  w.set_u32("general.alignment", alignment);
  const std::vector<float> one = {1.0f};
  const std::vector<float> three = {2.0f, 3.0f, 4.0f};
  w.add_tensor("one", {1}, DType::F32, as_bytes(one));
  w.add_tensor("three", {3}, DType::F32, as_bytes(three));
  const auto bytes = w.to_bytes();
  const auto r = Reader::from_bytes(bytes, "mem.gguf");
  EXPECT_EQ(r->alignment(), alignment);
  EXPECT_EQ(r->data_offset() % alignment, 0u);
  for (const TensorInfo& t : r->tensors()) EXPECT_EQ(t.offset % alignment, 0u) << t.name;
  EXPECT_EQ(r->require_tensor("three").offset, std::max<uint64_t>(4, alignment));
  float last = 0;
  std::memcpy(&last, r->tensor_data(r->require_tensor("three")).data() + 8, 4);
  EXPECT_EQ(last, 4.0f);
}

INSTANTIATE_TEST_SUITE_P(Alignments, GgufAlignment, ::testing::Values(1u, 4u, 32u, 64u, 4096u));

TEST(GgufRoundTrip, DefaultAlignmentIs32) {
  Writer w;
  const std::vector<float> v = {1.0f};
  w.add_tensor("t", {1}, DType::F32, as_bytes(v));
  const auto bytes = w.to_bytes();
  const auto r = Reader::from_bytes(bytes, "mem.gguf");
  EXPECT_EQ(r->alignment(), 32u);
  EXPECT_EQ(r->data_offset() % 32, 0u);
  EXPECT_EQ(bytes.size() % 32, 0u);  // the last tensor is padded too
}

TEST(GgufRoundTrip, SettingAKeyAgainReplacesItInPlace) {
  Writer w;
  w.set_u32("first", 1);
  w.set_u32("second", 2);
  w.set_string("first", "replaced");
  const auto bytes = w.to_bytes();
  const auto r = Reader::from_bytes(bytes, "mem.gguf");
  ASSERT_EQ(r->metadata().size(), 2u);
  EXPECT_EQ(r->metadata()[0].first, "first");
  EXPECT_EQ(r->get_string("first"), "replaced");
}

TEST(GgufRoundTrip, HandBuiltVersion2ImageReads) {
  ImageBuilder b;
  b.header(2, 1, 2).kv_string("general.architecture", "llama").kv_u32("llama.block_count", 7);
  b.tensor_info("t", {2, 2}, 0, 0).pad_to(32);
  for (float x : {1.0f, 2.0f, 3.0f, 4.0f}) b.scalar(x);
  const auto r = Reader::from_bytes(b.bytes, "v2.gguf");
  EXPECT_EQ(r->version(), 2u);
  EXPECT_EQ(r->get_string("general.architecture"), "llama");
  EXPECT_EQ(r->require_int("llama.block_count"), 7);
  EXPECT_EQ(r->data_offset() % 32, 0u);
  float x = 0;
  std::memcpy(&x, r->tensor_data(r->require_tensor("t")).data() + 12, 4);
  EXPECT_EQ(x, 4.0f);
}

TEST(GgufRoundTrip, ZeroSizedTensorIsAccepted) {
  ImageBuilder b;
  b.header(3, 2, 0).tensor_info("empty", {0, 4}, 0, 0).tensor_info("one", {1}, 0, 0).pad_to(32);
  b.scalar(5.0f);
  const auto r = Reader::from_bytes(b.bytes, "zero.gguf");
  EXPECT_EQ(r->require_tensor("empty").nbytes, 0u);
  EXPECT_EQ(r->require_tensor("empty").n_elements(), 0);
}

TEST(GgufWriter, WritesAtomicallyAndTheFileReadsBack) {
  const auto dir = std::filesystem::temp_directory_path() / ("navee_gguf_writer_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "model.gguf";
  Writer w;
  w.set_string("general.name", "on disk");
  const std::vector<float> v(64, 0.25f);
  w.add_tensor("w", {16, 4}, DType::F32, as_bytes(v));
  w.write(path);
  const auto r = Reader::open(path);
  EXPECT_EQ(r->display_name(), path.string());
  EXPECT_EQ(r->get_string("general.name"), "on disk");
  EXPECT_EQ(r->file_size(), w.to_bytes().size());
  EXPECT_EQ(r->tensor_data(r->require_tensor("w")).size(), 256u);
  size_t entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1u);  // no temporary file left behind
  std::filesystem::remove_all(dir);
}

TEST(GgufWriter, FailedWriteLeavesNoFile) {
  Writer w;
  w.set_u32("k", 1);
  const auto path = std::filesystem::temp_directory_path() / "navee_no_such_dir_h2" / "x.gguf";
  try {
    w.write(path);
    ADD_FAILURE() << "write into a missing directory did not throw";
  } catch (const navee::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(GgufWriter, RefusesBadTensorsAndMixedArrays) {
  Writer w;
  const std::vector<float> v(3, 0.0f);
  try {
    w.add_tensor("t", {4}, DType::F32, as_bytes(v));
    ADD_FAILURE() << "wrong data size accepted";
  } catch (const navee::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("tensor 't': 12 bytes of data, expected 16"));
  }
  std::vector<std::byte> q(34);
  EXPECT_THROW(w.add_tensor("q", {16, 2}, DType::Q8_0, q), navee::Error);  // 16 is not a multiple of 32
  w.add_tensor("ok", {3}, DType::F32, as_bytes(v));
  EXPECT_THROW(w.add_tensor("ok", {3}, DType::F32, as_bytes(v)), navee::Error);
  w.set("mixed", Value{Array{ValueType::UINT8, {Value{uint8_t{1}}, Value{int32_t{2}}}}});
  try {
    (void)w.to_bytes();
    ADD_FAILURE() << "mixed array accepted";
  } catch (const navee::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("metadata key 'mixed': array item 1 has type i32"));
  }
}

// Streamed tensors: the bytes a fill function writes land exactly where copied bytes would, the fill
// sees the tensor's full size, and it runs during each write, not when the tensor is added.
TEST(GgufWriter, StreamedTensorsGiveTheSameImageAsCopiedOnes) {
  const std::vector<float> first = {1, 2, 3, 4, 5, 6};
  std::vector<std::byte> quant(2 * 34);
  for (size_t i = 0; i < quant.size(); ++i) quant[i] = static_cast<std::byte>(i * 7 + 1);
  Writer copied;
  copied.set_u32("general.alignment", 64);
  copied.add_tensor("first", {3, 2}, DType::F32, as_bytes(first));
  copied.add_tensor("quant", {32, 2}, DType::Q8_0, quant);
  copied.add_tensor("last", {1}, DType::F32, as_bytes(std::vector<float>{9}));

  int calls = 0;
  std::vector<size_t> sizes;
  Writer streamed;
  streamed.set_u32("general.alignment", 64);
  streamed.add_tensor_source("first", {3, 2}, DType::F32, [&](std::span<std::byte> dst) {
    ++calls;
    sizes.push_back(dst.size());
    for (std::byte b : dst) EXPECT_EQ(b, std::byte{0});  // handed over zeroed
    std::memcpy(dst.data(), first.data(), 24);
  });
  streamed.add_tensor_source("quant", {32, 2}, DType::Q8_0, [&](std::span<std::byte> dst) {
    ++calls;
    sizes.push_back(dst.size());
    std::copy(quant.begin(), quant.end(), dst.begin());
  });
  streamed.add_tensor("last", {1}, DType::F32, as_bytes(std::vector<float>{9}));
  EXPECT_EQ(calls, 0);
  EXPECT_EQ(streamed.to_bytes(), copied.to_bytes());
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(sizes, (std::vector<size_t>{24, 68}));

  const auto dir = std::filesystem::temp_directory_path() / ("navee_gguf_stream_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  streamed.write(dir / "s.gguf");
  EXPECT_EQ(calls, 4);
  const auto r = Reader::open(dir / "s.gguf");
  const auto q = r->tensor_data(r->require_tensor("quant"));
  EXPECT_TRUE(std::equal(q.begin(), q.end(), quant.begin(), quant.end()));
  EXPECT_EQ(r->require_tensor("first").offset % 64, 0u);
  EXPECT_EQ(r->file_size(), copied.to_bytes().size());
  std::filesystem::remove_all(dir);
}

TEST(GgufWriter, AFailingFillAbortsTheWriteAndLeavesNoFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("navee_gguf_fill_fail_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  Writer w;
  w.add_tensor_source("w", {8}, DType::F32, [](std::span<std::byte>) { navee::fail("generator ran out of luck"); });
  try {
    w.write(dir / "x.gguf");
    ADD_FAILURE() << "a throwing fill did not fail the write";
  } catch (const navee::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("generator ran out of luck"));
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));  // neither the file nor its temporary
  std::filesystem::remove_all(dir);
}

TEST(GgufWriter, StreamedTensorsAreCheckedWhenAdded) {
  Writer w;
  const auto noop = [](std::span<std::byte>) {};
  EXPECT_THROW(w.add_tensor_source("q", {16, 2}, DType::Q8_0, noop), navee::Error);  // 16 is not a multiple of 32
  EXPECT_THROW(w.add_tensor_source("neg", {4, -1}, DType::F32, noop), navee::Error);
  EXPECT_THROW(w.add_tensor_source("empty", {4}, DType::F32, Writer::TensorFill{}), navee::Error);
  w.add_tensor_source("ok", {4}, DType::F32, noop);
  EXPECT_THROW(w.add_tensor("ok", {4}, DType::F32, as_bytes(std::vector<float>(4))), navee::Error);
}

TEST(GgufWriter, RefusesBadAlignment) {
  Writer w;
  w.set_u32("general.alignment", 48);
  EXPECT_THROW((void)w.to_bytes(), navee::Error);
  w.set_i32("general.alignment", 32);
  EXPECT_THROW((void)w.to_bytes(), navee::Error);
}

}  // namespace
}  // namespace navee::gguf
