// Writes a few small, valid GGUF files made by navee's writer into a folder, as seeds for the GGUF fuzzers:
// together they cover every value type, string and nested arrays, several tensor types, and non-default
// alignment, so that mutations start from inputs that already get deep into the reader.
//   navee_fuzz_seeds_gguf OUT_DIR

#include <navee/core/error.hpp>
#include <navee/gguf/writer.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

namespace {

using navee::DType;
using navee::gguf::Array;
using navee::gguf::Value;
using navee::gguf::ValueType;
using navee::gguf::Writer;

std::vector<std::byte> filled(size_t n, uint8_t seed) {
  std::vector<std::byte> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = static_cast<std::byte>(seed + i * 7);
  return v;
}

Writer every_value_type() {
  Writer w;
  w.set("u8", Value{uint8_t{1}});
  w.set("i8", Value{int8_t{-1}});
  w.set("u16", Value{uint16_t{2}});
  w.set("i16", Value{int16_t{-2}});
  w.set("u32", Value{uint32_t{3}});
  w.set("i32", Value{int32_t{-3}});
  w.set("f32", Value{0.5f});
  w.set("bool", Value{true});
  w.set("string", Value{std::string("text")});
  w.set("u64", Value{uint64_t{4}});
  w.set("i64", Value{int64_t{-4}});
  w.set("f64", Value{0.25});
  w.set("strings", Value{Array{ValueType::STRING, {Value{std::string("<s>")}, Value{std::string("a")}}}});
  w.set("nested", Value{Array{ValueType::ARRAY, {Value{Array{ValueType::INT32, {Value{int32_t{7}}}}}}}});
  return w;
}

Writer small_model(uint32_t alignment) {
  Writer w;
  w.set_string("general.architecture", "llama");
  w.set_u32("general.alignment", alignment);
  w.set_u32("llama.block_count", 1);
  w.set("tokenizer.ggml.tokens",
        Value{Array{ValueType::STRING, {Value{std::string("<unk>")}, Value{std::string("x")}}}});
  w.add_tensor("token_embd.weight", {4, 2}, DType::F32, filled(32, 1));
  w.add_tensor("blk.0.attn_q.weight", {32, 1}, DType::Q8_0, filled(34, 2));
  w.add_tensor("blk.0.ffn_up.weight", {256}, DType::Q4_K, filled(144, 3));
  w.add_tensor("output_norm.weight", {8}, DType::F16, filled(16, 4));
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  try {
    const std::filesystem::path out = argv[1];
    std::filesystem::create_directories(out);
    every_value_type().write(out / "seed-values.gguf");
    small_model(32).write(out / "seed-model-align32.gguf");
    small_model(1).write(out / "seed-model-align1.gguf");
    small_model(64).write(out / "seed-model-align64.gguf");
    Writer empty;
    empty.write(out / "seed-empty.gguf");
  } catch (const navee::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
