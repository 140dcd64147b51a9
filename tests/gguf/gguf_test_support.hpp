#pragma once
// Helpers for the GGUF tests: a byte-level image builder (to make files the writer refuses to make: old
// versions, malformed fields) and a way to capture the reader's error message.

#include <navee/core/error.hpp>
#include <navee/gguf/reader.hpp>
#include <navee/gguf/writer.hpp>

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace navee::gguf::test {

class ImageBuilder {
 public:
  template <typename T>
  ImageBuilder& scalar(T v) {
    const size_t at = bytes.size();
    bytes.resize(at + sizeof(T));
    std::memcpy(bytes.data() + at, &v, sizeof(T));
    return *this;
  }
  ImageBuilder& u8(uint8_t v) { return scalar(v); }
  ImageBuilder& u32(uint32_t v) { return scalar(v); }
  ImageBuilder& u64(uint64_t v) { return scalar(v); }
  ImageBuilder& i64(int64_t v) { return scalar(v); }
  ImageBuilder& str(std::string_view s) {
    u64(s.size());
    for (char c : s) bytes.push_back(static_cast<std::byte>(c));
    return *this;
  }
  ImageBuilder& header(uint32_t version, uint64_t n_tensors, uint64_t n_kv) {
    return u32(kMagic).u32(version).u64(n_tensors).u64(n_kv);
  }
  ImageBuilder& kv_u32(std::string_view key, uint32_t v) { return str(key).u32(4).u32(v); }
  ImageBuilder& kv_string(std::string_view key, std::string_view v) { return str(key).u32(8).str(v); }
  ImageBuilder& tensor_info(std::string_view name, const std::vector<int64_t>& ne, uint32_t type, uint64_t offset) {
    str(name).u32(static_cast<uint32_t>(ne.size()));
    for (int64_t d : ne) i64(d);
    return u32(type).u64(offset);
  }
  ImageBuilder& pad_to(size_t alignment) {
    while (bytes.size() % alignment != 0) bytes.push_back(std::byte{0});
    return *this;
  }
  ImageBuilder& zeros(size_t n) {
    bytes.insert(bytes.end(), n, std::byte{0});
    return *this;
  }

  std::vector<std::byte> bytes;
};

// The message of the navee::Error that reading `bytes` throws (a test failure when it does not throw).
inline std::string read_error(const std::vector<std::byte>& bytes, const ReadLimits& limits = {}) {
  try {
    Reader::from_bytes(bytes, "test.gguf", limits);
  } catch (const navee::Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "reading the image did not throw";
  return {};
}

inline std::span<const std::byte> as_bytes(const std::vector<float>& v) { return std::as_bytes(std::span(v)); }

// A small valid file with metadata of several types and two tensors of different types.
inline std::vector<std::byte> small_valid_image() {
  Writer w;
  w.set_string("general.architecture", "llama");
  w.set_u32("llama.block_count", 2);
  w.set("tokenizer.ggml.tokens", Value{Array{ValueType::STRING, {Value{std::string("<s>")}, Value{std::string("a")}}}});
  w.set_f32("llama.rope.freq_base", 10000.0f);
  const std::vector<float> a = {1, 2, 3, 4, 5, 6, 7, 8};
  w.add_tensor("a.weight", {4, 2}, DType::F32, as_bytes(a));
  std::vector<std::byte> q8(34, std::byte{0x11});  // one Q8_0 block
  w.add_tensor("b.weight", {32}, DType::Q8_0, q8);
  return w.to_bytes();
}

}  // namespace navee::gguf::test
